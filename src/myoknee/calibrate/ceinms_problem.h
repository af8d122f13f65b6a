// A calibration problem from CEINMS users' files: the subject XML (MTUs, DoFs and their MTU
// sets, curves; muscle/ceinms_subject.h), the excitation generator, one step of the calibration
// XML and the trials' inputData (lmt, moment arms per DoF, EMG, external torques), each trial read
// by io::readCeinmsTrialTables and prepared by muscle::makeCeinmsOpenLoopTrial. ceinms.md §1, §5, §8.
#pragma once

#include "myoknee/calibrate/calibration.h"
#include "myoknee/io/ceinms.h"
#include "myoknee/io/ceinms_calibration.h"

#include <string>
#include <vector>

namespace myoknee::calibrate {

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
