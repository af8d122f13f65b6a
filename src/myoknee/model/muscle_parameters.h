// The parameters of a Hill-type muscle as the spec and the compiled model carry them (SI units):
// the five every muscle stage uses, and the Millard2012 curve parameters. io::readOsim fills them
// from the file (OpenSim's defaults where a property is absent); it is the only place that knows
// their XML names, which the comments give.
#pragma once

namespace myoknee::model {

/// The Hill parameters shared by the Millard, rigid-tendon and CEINMS muscles.
struct MuscleParameters {
  double maxIsometricForce = 0;        ///< max_isometric_force Fmax [N]
  double optimalFibreLength = 0;       ///< optimal_fiber_length lopt [m]
  double tendonSlackLength = 0;        ///< tendon_slack_length lts [m]
  double pennationAngleAtOptimal = 0;  ///< pennation_angle_at_optimal α0 [rad]
  double maxContractionVelocity = 10;  ///< max_contraction_velocity vmax [lopt/s]
};

/// ActiveForceLengthCurve (OpenSim 4 defaults). Curviness is fixed at 1 by OpenSim.
struct ActiveForceLengthParams {
  double minNormActiveFibreLength = 0.47;   ///< min_norm_active_fiber_length
  double transitionNormFibreLength = 0.73;  ///< transition_norm_fiber_length
  double maxNormActiveFibreLength = 1.8;    ///< max_norm_active_fiber_length
  double shallowAscendingSlope = 0.8;       ///< shallow_ascending_slope
  double minimumValue = 0.1;                ///< minimum_value
};

/// ForceVelocityCurve (OpenSim 4 defaults); x = normalised fibre velocity (> 0 lengthening).
struct ForceVelocityParams {
  double concentricSlopeAtVmax = 0;                  ///< concentric_slope_at_vmax
  double concentricSlopeNearVmax = 0.25;             ///< concentric_slope_near_vmax
  double isometricSlope = 5;                         ///< isometric_slope
  double eccentricSlopeAtVmax = 0;                   ///< eccentric_slope_at_vmax
  double eccentricSlopeNearVmax = 0.15;              ///< eccentric_slope_near_vmax
  double maxEccentricVelocityForceMultiplier = 1.4;  ///< max_eccentric_velocity_force_multiplier
  double concentricCurviness = 0.6;                  ///< concentric_curviness
  double eccentricCurviness = 0.9;                   ///< eccentric_curviness
};

/// FiberForceLengthCurve; the optional stiffnesses and curviness default (all three unset) to
/// kIso = 2/(e1 − e0), kLow = 0.2, curviness 0.75, as OpenSim 4 does. Negative = unset.
struct FibreForceLengthParams {
  double strainAtZeroForce = 0;          ///< strain_at_zero_force e0
  double strainAtOneNormForce = 0.7;     ///< strain_at_one_norm_force e1
  double stiffnessAtLowForce = -1;       ///< stiffness_at_low_force
  double stiffnessAtOneNormForce = -1;   ///< stiffness_at_one_norm_force
  double curviness = -1;                 ///< curviness
};

/// TendonForceLengthCurve; unset optionals default to kIso = 1.375/e0, fToe = 2/3, curviness 0.5.
struct TendonForceLengthParams {
  double strainAtOneNormForce = 0.049;   ///< strain_at_one_norm_force e0
  double stiffnessAtOneNormForce = -1;   ///< stiffness_at_one_norm_force
  double normForceAtToeEnd = -1;         ///< norm_force_at_toe_end
  double curviness = -1;                 ///< curviness
};

/// The parameters of the four curves of a Millard2012EquilibriumMuscle (each curve's element of
/// the same name in the file). A Thelen2003Muscle, which has none of them, keeps the defaults.
struct MillardCurveParameters {
  ActiveForceLengthParams activeForceLength;
  ForceVelocityParams forceVelocity;
  FibreForceLengthParams fibreForceLength;
  TendonForceLengthParams tendonForceLength;
};

}  // namespace myoknee::model
