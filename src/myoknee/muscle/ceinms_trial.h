// One trial of CEINMS users' files as the open-loop simulation takes it (muscle/open_loop.h): the
// tables of the trial's inputData (io::readCeinmsTrialTables: lmt, moment arms per DoF, EMG,
// external torques) through the subject's DoF sets and the excitation generator. Columns are
// matched by name (CEINMS requires equal order; we do not). ../shared/specs/ceinms.md §1, §5, §8.
// The calibration (calibrate/ceinms_problem.h) and CEINMS's execution (solve/ceinms_execution.h)
// prepare their trials here. Reads no file.
#pragma once

#include "myoknee/io/ceinms.h"
#include "myoknee/io/ceinms_calibration.h"
#include "myoknee/muscle/open_loop.h"

#include <string>
#include <vector>

namespace myoknee::muscle {

/// The trial `tables` (read for `dofs`, in that order) prepared for the open-loop simulation of
/// `muscles` (subject MTU names) on `dofs`. Moment arms are taken for the MTUs of each DoF's
/// mtuNameSet (others are 0); the external moment column is "<dof>_moment" or "<dof>", at the first
/// row with t ≥ t_frame − 1e-4 s; each frame is paired with the first EMG sample with
/// t + emDelay ≥ t_frame − 1e-4 s; the excitations are the generator's linear map of the EMG
/// channels (unclamped). Throws InputError (file, column/row, what) on missing columns, moment-arm
/// tables whose rows or times differ from the lmt table's, external torques or EMG that end before
/// the last frame, a DoF the subject lacks or an MTU without an <excitation>. Appends warnings (an
/// EMG channel with no signal, excitations outside [0, 1]).
OpenLoopTrial makeCeinmsOpenLoopTrial(const io::CeinmsSubject& subject, const io::CeinmsExcitationMap& map,
                                      const std::vector<std::string>& muscles, const std::vector<std::string>& dofs,
                                      const std::string& name, const io::CeinmsTrialTables& tables,
                                      std::vector<std::string>& warnings);

}  // namespace myoknee::muscle
