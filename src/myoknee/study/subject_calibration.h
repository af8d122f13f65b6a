// A subject's muscle–tendon calibration from the study's files (the seed's §2.2.2 on an OpenSim
// model; calibrate/model_problem.h), the step before its calibrated EMG-assisted runs:
//
//   per calibration trial: model, coordinates, external loads, EMG through the subject's map
//     ─► the trial stage (ID, muscle paths, ẽ(t − d)) with the calibrated variant's low-pass and delay
//     ─► the hybrid EMG-assisted solution at the starting values (CEINMS's hybrid mode: muscles with
//        EMG fixed to it, the others found to match the moments): the excitations of the muscles
//        without EMG, which the open-loop simulation then takes as given (synthesised once, at the
//        start, not re-synthesised per evaluation as CEINMS's hybrid calibration does)
//     ─► the knee's medial/lateral force as a linear map of the muscle forces
//   all trials ─► CalibrationProblem (the seed's objective, Eq. 1) ─► simulated annealing
//   result ─► the calibrated muscles as a CEINMS subject (what EMG-assisted runs take) and as an
//        .osim (F0·s, l0, lts; for OpenSim), and a report (objective, parameters, RMSE, peaks).
#pragma once

#include "myoknee/calibrate/calibration.h"
#include "myoknee/io/ceinms.h"
#include "myoknee/io/osim.h"
#include "myoknee/study/study_spec.h"

#include <cstdint>
#include <string>
#include <vector>

namespace myoknee::study {

struct SubjectCalibrationSettings {
  std::uint64_t seed = 1;
  long maxEvaluations = 0;  ///< 0: the subject's calibration_evaluations, else CEINMS's 200000
  calibrate::CalibrationProgress progress;
};

struct SubjectCalibration {
  std::string subject, variant;  ///< the subject, and the calibrated variant whose settings were used
  calibrate::CalibrationProblem problem;
  calibrate::CalibrationResult result;
  io::CeinmsSubject calibrated;                 ///< every calibrated muscle (curves, mtus, dofs)
  std::vector<io::OsimMuscleValues> osim;       ///< F0·s, l0, lts per calibrated muscle
  std::vector<std::string> warnings;
  std::string report;                           ///< the text of calibration_report.txt
};

/// The calibration problem of `subject` (everything above up to the SA; self-contained: its trials
/// are copies). Throws InputError for bad input.
calibrate::CalibrationProblem makeSubjectCalibrationProblem(const SubjectSpec& subject, const VariantSpec& variant,
                                                            std::vector<std::string>& warnings);

/// Calibrates `subject` on its calibration trials with the settings of `variant` (an EMG-assisted
/// variant: tracked coordinates, low-pass, delay). Throws InputError for bad input.
SubjectCalibration calibrateSubject(const SubjectSpec& subject, const VariantSpec& variant, const SubjectCalibrationSettings& settings);

/// Writes <folder>/calibrated_subject.xml (CEINMS), calibrated.osim (the subject's model with the
/// calibrated values) and calibration_report.txt, as a unit (a temporary sibling folder renamed
/// into place; an existing folder is replaced).
void writeSubjectCalibration(const SubjectCalibration& c, const SubjectSpec& subject, const std::string& folder);

/// The calibrated muscles of a committed calibration folder (its calibrated_subject.xml).
std::vector<io::CeinmsMtuSpec> readSubjectCalibration(const std::string& folder);

}  // namespace myoknee::study
