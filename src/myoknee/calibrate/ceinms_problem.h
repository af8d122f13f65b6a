// A calibration problem from CEINMS users' files: the subject XML (MTUs, DoFs and their MTU
// sets, curves), the excitation generator, one step of the calibration XML and the trials'
// inputData (lmt, moment arms per DoF, EMG, external torques). Columns are matched by name
// (CEINMS requires equal order; we do not). ceinms.md §1, §5, §8.
#pragma once

#include "myoknee/calibrate/calibration.h"
#include "myoknee/io/ceinms.h"
#include "myoknee/io/ceinms_calibration.h"

#include <string>
#include <vector>

namespace myoknee::calibrate {

/// The curves of the subject's mtuDefault (CEINMS's defaults for any it does not give).
muscle::CeinmsCurves ceinmsSubjectCurves(const io::CeinmsSubject& subject);

/// One subject MTU's parameters (mtuDefault's damping and percentageChange where the MTU gives none).
OpenLoopMtuParameters ceinmsMtuParameters(const io::CeinmsSubject& subject, const io::CeinmsMtuSpec& mtu);

/// One trial prepared for the open-loop simulation of `muscles` (subject MTU names) on `dofs`.
/// Moment arms are read for the MTUs of each DoF's mtuNameSet (others are 0); the ID moment
/// column is "<dof>_moment" or "<dof>"; each frame is paired with the first EMG sample with
/// t + emDelay ≥ t_frame − 1e-4 s. Throws InputError (file, column/row, what) on missing columns,
/// moment-arm times that differ from the lmt times, or EMG that ends before the last frame.
/// Appends warnings (an EMG channel with no signal, excitations outside [0, 1]).
OpenLoopTrial makeCeinmsOpenLoopTrial(const io::CeinmsSubject& subject, const io::CeinmsExcitationMap& map,
                                      const std::vector<std::string>& muscles, const std::vector<std::string>& dofs,
                                      const std::string& name, const io::CeinmsInputData& input,
                                      std::vector<std::string>& warnings);

/// Appends to p.parameters the coordinates of `parameters` (CEINMS's <parameterSet>: global, single,
/// muscleGroups; absolute or relative ranges) over `muscles` (p.start's names, in order). Warns about
/// starting values outside their ranges (the search starts at the bound). Throws InputError for a
/// listed MTU that is not in `muscles`.
void addCalibrationParameters(CalibrationProblem& p, const std::vector<std::string>& muscles,
                              const std::vector<io::CeinmsCalibrationParameter>& parameters, std::vector<std::string>& warnings);

/// The problem of one calibration step: the MTUs of the step's DoFs (subject order), its
/// parameters as coordinates (global, single, muscleGroups; absolute or relative ranges), the
/// trials. Warns about starting values outside their ranges (the search starts at the bound).
CalibrationProblem makeCeinmsCalibrationProblem(const io::CeinmsSubject& subject, const io::CeinmsExcitationMap& map,
                                                const io::CeinmsCalibrationStep& step,
                                                const std::vector<std::string>& trialFiles,
                                                std::vector<std::string>& warnings);

/// SA settings of the calibration XML (seed from the caller).
SimulatedAnnealingSettings ceinmsAnnealingSettings(const io::CeinmsCalibrationSettings& s, std::uint64_t seed);

}  // namespace myoknee::calibrate
