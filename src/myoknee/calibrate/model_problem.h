// A calibration problem from an OpenSim model and its prepared trials (mechanics/trial.h), the
// route OpenSim users take (the seed's §2.2.2; CEINMS users' route is ceinms_problem.h):
//
//   trial (IK coordinates, ID moments, muscle paths, EMG ẽ(t − d) at the frames)
//     ─► OpenLoopTrial: lmt and moment arms of the muscles that span the calibrated DoFs, the ID
//        moments of those DoFs (couplers folded), the excitations at the frames (EMG where a muscle
//        has a channel; otherwise the caller's synthesised excitations, e.g. the hybrid solution's,
//        CEINMS's hybrid mode), activation stepped once per frame from rest at the first frame, as
//        the EMG-assisted solver does (solve/emg_assisted.h), so the calibrated model is the one it runs
//   knee ─► the medial and lateral tibiofemoral force as an exact linear map of the muscle forces
//        (mechanics::calcKneeCompartmentMap), for the seed's Eq. 1 contact terms
//   muscles' starting values ─► the model's (muscle/ceinms_conversion.h), c1 = c2 = −0.5, A = −1
//        (the EMG-assisted defaults)
//   parameters ─► as CEINMS's <parameterSet> expresses them (ceinms_problem.h), by default the
//        seed's set (defaultModelCalibrationParameters).
#pragma once

#include "myoknee/calibrate/calibration.h"
#include "myoknee/io/ceinms_calibration.h"
#include "myoknee/mechanics/knee_compartments.h"
#include "myoknee/mechanics/trial.h"
#include "myoknee/model/model.h"

#include <string>
#include <vector>

namespace myoknee::calibrate {

struct ModelCalibrationTrial {
  std::string name;
  const mechanics::Trial* trial = nullptr;  ///< with inverse dynamics, muscle paths and EMG
  /// frames × model muscles: excitations for the muscles without EMG (NaN or empty: none; such a
  /// muscle then has no excitation and no force in the open-loop simulation).
  Eigen::MatrixXd synthesised;
  const mechanics::KneeCompartmentMap* contact = nullptr;  ///< optional: the seed's contact terms
};

struct ModelCalibrationSettings {
  std::vector<std::string> dofs;  ///< calibrated coordinates (e.g. hip_flexion_l knee_angle_l ankle_angle_l)
  /// CEINMS <parameterSet> entries; empty: defaultModelCalibrationParameters.
  std::vector<io::CeinmsCalibrationParameter> parameters;
  double c1 = -0.5, c2 = -0.5, shapeFactor = -1;  ///< starting activation parameters
  double momentArmThreshold = 1e-4;               ///< [m] a muscle spans a DoF above this at some frame
  CalibrationObjectiveForm form = CalibrationObjectiveForm::seed;
  double medialWeight = 0.05, lateralWeight = 0.05;  ///< φ, ϕ [1/N] (calibration.h)
  /// A 12-DoF knee: its secondary coordinates (prescribed by the trial's kinematics, e.g. COMAK's)
  /// folded onto secondaryDriver, one of the dofs (mechanics::SecondaryFold): the driver's moment
  /// arms and ID moment include the coupled motion, so the vasti count through the patella.
  std::vector<std::string> secondaryCoordinates;
  std::string secondaryDriver;
};

/// The seed's parameter set over `muscles` with functional `groups` (lists of muscle names):
/// c1, c2 per muscle in [−0.95, −0.05], shapeFactor per muscle in [−2.999, −0.001], optimal fibre
/// length and tendon slack length per muscle relative in [0.85, 1.15], strength coefficient per
/// group in [0.5, 2.5] (CEINMS's example calibration, shared/data/ceinms/reference-calibration).
std::vector<io::CeinmsCalibrationParameter> defaultModelCalibrationParameters(const std::vector<std::vector<std::string>>& groups);

/// Functional groups: muscles with the same sign pattern of their mean moment arms over the
/// calibrated DoFs (0 where a muscle does not span a DoF), in order of first appearance.
std::vector<std::vector<std::string>> functionalGroups(const std::vector<std::string>& muscles,
                                                       const std::vector<Eigen::VectorXd>& meanMomentArms, double threshold);

/// The problem over every trial. Muscles: those spanning a calibrated DoF in any trial (model
/// order). Throws InputError for an unknown or non-free DoF, a trial without ID, paths or EMG, or
/// a DoF whose ID moment does not vary in a trial. Appends warnings (muscles without any excitation).
CalibrationProblem makeModelCalibrationProblem(const model::Model& model, const std::vector<ModelCalibrationTrial>& trials,
                                               const ModelCalibrationSettings& settings, std::vector<std::string>& warnings);

}  // namespace myoknee::calibrate
