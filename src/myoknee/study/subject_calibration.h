// A subject's muscle–tendon calibration from the study's files (the seed's §2.2.2 on an OpenSim
// model; calibrate/model_problem.h), the step before its calibrated EMG-assisted runs:
//
//   per calibration trial: model, coordinates, external loads, EMG through the subject's map
//     ─► the trial stage (ID, muscle paths, ẽ(t − d)) with the calibrated variant's low-pass and delay
//     ─► the hybrid EMG-assisted solution at the starting values (CEINMS's hybrid mode: muscles with
//        EMG fixed to it, the others found to match the moments): the excitations of the muscles
//        without EMG, which the open-loop simulation then takes as given (synthesised once, at the
//        start, as the seed does with CEINMS: hybrid mode, then CEINMS's calibration, always open-loop)
//     ─► the knee's medial/lateral force as a linear map of the muscle forces
//   all trials ─► CalibrationProblem (the seed's objective, Eq. 1) ─► simulated annealing
//   a variant with muscle_model="seed" is calibrated on the seed's muscle (the open-loop force
//     a·Fmax·fL·fV·cos α with the model's Millard curves, no passive force: muscle/open_loop.h,
//     OpenLoopTrial::seedCurves; the hybrid synthesis with the same rigid-tendon force), the muscle
//     its runs use, instead of CEINMS's stiff-tendon muscle
//   result ─► the calibrated muscles as a CEINMS subject (what EMG-assisted runs take) and as an
//        .osim (F0·s, l0, lts; for OpenSim), and a report (objective, parameters, RMSE, peaks).
//
// With a COMAK variant (a 12-DoF knee) the calibration is iterated with the knee's secondary
// kinematics (the seed's Fig. 1 and §2.2.2):
//   kinematics₀ = the uncalibrated static-optimisation COMAK (β = 0, no activation dynamics) on
//   each calibration trial; then for k = 1, 2, …:
//     the trial stage at kinematics_{k−1} (the solved secondary coordinates prescribed, folded onto
//     knee flexion for the moment arms and ID moment: mechanics::SecondaryFold; the contact map is
//     the knee joint's reaction at that pose) ─► calibrate (the first from the model's values; the
//     next continue from the previous optimum at its last stage's temperature)
//     ─► the variant's COMAK with the calibrated muscles ─► kinematics_k and muscle forces
//   until every calibrated value (as a fraction of its range) and every muscle's COMAK force change
//   by less than the subject's calibration_tolerance from iteration k − 1 (or calibration_iterations
//   is reached: reported).
#pragma once

#include "myoknee/calibrate/calibration.h"
#include "myoknee/io/ceinms.h"
#include "myoknee/io/osim.h"
#include "myoknee/io/table.h"
#include "myoknee/study/study_spec.h"

#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace myoknee::study {

/// One calibration of the loop with the 12-DoF knee.
struct KneeCalibrationIteration {
  int iteration = 0;  ///< 1, 2, …
  double objectiveStart = 0, objectiveEnd = 0;
  long evaluations = 0;
  /// Largest change from the previous iteration (NaN at the first): of an SA coordinate (c1, c2, A,
  /// l0 and lts factors per muscle, strength per group) as a fraction of its range, and of a
  /// muscle's COMAK force over the calibration trials' frames, ‖F − F_previous‖ / ‖F_previous‖
  /// (the denominator at least 5 % of the largest muscle's ‖F_previous‖).
  double parameterChange = std::numeric_limits<double>::quiet_NaN();
  double forceChange = std::numeric_limits<double>::quiet_NaN();
  std::string parameterChanged, forceChanged;  ///< which value, which muscle
  int comakFrames = 0, comakUnconverged = 0;   ///< the COMAK runs with this iteration's muscles
};

struct SubjectCalibrationSettings {
  std::uint64_t seed = 1;
  long maxEvaluations = 0;  ///< 0: the subject's calibration_evaluations, else CEINMS's 200000
  calibrate::CalibrationProgress progress;
  /// COMAK variants: called after each iteration of the loop (its COMAK runs done).
  std::function<void(const KneeCalibrationIteration&)> iterationProgress;
};

struct SubjectCalibration {
  std::string subject, variant;  ///< the subject, and the calibrated variant whose settings were used
  std::string modelFile;         ///< the model calibrated (the variant's: the subject's or one of its <Model>s)
  calibrate::CalibrationProblem problem;
  calibrate::CalibrationResult result;
  io::CeinmsSubject calibrated;                 ///< every calibrated muscle (curves, mtus, dofs)
  std::vector<io::OsimMuscleValues> osim;       ///< F0·s, l0, lts per calibrated muscle
  std::vector<std::string> warnings;
  std::string report;                           ///< the text of calibration_report.txt
  std::vector<KneeCalibrationIteration> iterations;  ///< COMAK variants: the loop (else empty)
  bool converged = true;                        ///< COMAK variants: the loop met its tolerance
};

/// The calibration problem of `subject` (everything above up to the SA; self-contained: its trials
/// are copies). Throws InputError for bad input.
/// `kinematics` (trial name → coordinates table) replaces the calibration trials' coordinates
/// files (the loop's COMAK kinematics). A COMAK variant's problem folds the knee's secondary
/// coordinates (the variant's secondary_coordinates/secondary_driver, else COMAK's onto knee_flex_r).
calibrate::CalibrationProblem makeSubjectCalibrationProblem(const SubjectSpec& subject, const VariantSpec& variant,
                                                            std::vector<std::string>& warnings,
                                                            const std::map<std::string, io::Table>* kinematics = nullptr);

/// Calibrates `subject` on its calibration trials with the settings of `variant` (an EMG-assisted
/// variant: tracked coordinates, low-pass, delay; a COMAK variant: the loop above). Throws
/// InputError for bad input.
SubjectCalibration calibrateSubject(const SubjectSpec& subject, const VariantSpec& variant, const SubjectCalibrationSettings& settings);

/// Writes <folder>/calibrated_subject.xml (CEINMS), calibrated.osim (the calibrated model, c.modelFile,
/// with the calibrated values) and calibration_report.txt, as a unit (a temporary sibling folder renamed
/// into place; an existing folder is replaced).
void writeSubjectCalibration(const SubjectCalibration& c, const SubjectSpec& subject, const std::string& folder);

/// The calibrated subject of a committed calibration folder (its calibrated_subject.xml).
io::CeinmsSubject readSubjectCalibration(const std::string& folder);

}  // namespace myoknee::study
