// Static optimisation per frame, as OpenSim's StaticOptimization analysis (Anderson & Pandy 2001,
// J Biomech 34:153–161; OpenSim 3.3 StaticOptimizationTarget):
//
//     minimise   Σ_j w_j a_j² + Σ_k c_k²       (w_j = 1, or volume weighted, below)
//     subject to Σ_j r_ij F_j a_j + Σ_k o_k c_k = τ_i   for every free coordinate i
//                a_min ≤ a_j ≤ 1,  min_control_k ≤ c_k ≤ max_control_k
//
// a_j: muscle activations; F_j [N]: the rigid-tendon muscle's active force at a = 1
// (muscle/rigid_tendon.h) at the frame's fibre length and speed; r_ij [m]: moment arms with the
// coupler constraints enforced (r_i + Σ_d r_d ∂q_d/∂q_i); c_k: CoordinateActuator controls of
// optimal force o_k [N·m or N]; τ_i: inverse-dynamics generalized forces, those of a coupler-
// dependent coordinate folded onto its independent one (τ_i + τ_d ∂q_d/∂q_i). The free
// coordinates are those neither locked nor coupler-dependent (OpenSim's unconstrained ones).
// τ, r and the path lengths come from the trial stage (mechanics/trial.h).
// Each frame is one dense QP solved by solve::QPSolver (Goldfarb–Idnani), warm-started from the
// previous frame's active bounds (the solution is the same as a cold start; see QPStart).
//
// Volume weighting (the seed paper's Σ V_i a_i², after Happee 1994 / Praagman 2006: the cost
// of a muscle grows with its volume): V_j = Fmax_j·l0_j [N·m, ∝ volume through the specific
// tension], normalised by their mean over the force-producing muscles, w_j = V_j / mean(V), so an
// average muscle costs what it costs unweighted and the reserves' relative weight is unchanged.
#pragma once

#include "myoknee/mechanics/trial.h"
#include "myoknee/model/model.h"
#include "myoknee/solve/qp.h"
#include "myoknee/table.h"

#include <string>
#include <vector>

namespace myoknee::solve {

enum class MuscleForceConvention {
  /// F = Fmax·fL·fV·cos α, the rigid-tendon tendon force (OpenSim 4).
  TendonForce,
  /// F = Fmax·fL·fV, the fibre force without cos α (what OpenSim 3.3's SO uses and writes).
  FibreForceOpenSim33,
};

struct StaticOptimizationSettings {
  /// How runStaticOptimizationTrial prepares the trial (6 Hz low-pass by default; the range).
  mechanics::TrialSettings trial;
  MuscleForceConvention convention = MuscleForceConvention::FibreForceOpenSim33;
  /// Subtract the moments of the passive muscle forces (Fmax·fPE, same convention) from τ.
  bool subtractPassive = false;
  double minActivation = 0;  ///< lower bound of the activations
  double maxActivation = 1;
  int maxIterations = 500;   ///< QP active-set changes per frame
  bool volumeWeighted = false;  ///< w_j = Fmax_j·l0_j / mean (see above); else w_j = 1
  bool warmStart = true;        ///< start each frame's QP from the previous frame's active bounds
};

struct StaticOptimizationFrame {
  double time = 0;
  QPStatus status = QPStatus::IterationLimit;
  int iterations = 0;
  double kktResidual = 0;
  double maxMomentError = 0;  ///< max_i |Σ r F a + Σ o c − τ_i| at the solution [N·m or N]
  /// Largest |o_k c_k| of the coordinate actuators (reserves, residuals) [N·m or N]: how much of
  /// the moments the muscles did not produce.
  double maxReserve = 0;
  int maxReserveColumn = -1;  ///< its column in activation / force (-1 without actuators)
};

struct StaticOptimizationResult {
  Table activation;  ///< "Static Optimization": muscle activations then actuator controls
  Table force;       ///< muscle forces a·F [N] then actuator forces c·o
  /// Per constrained coordinate (labels as inverse dynamics, e.g. knee_angle_r_moment): the
  /// target τ the muscles and actuators meet, and the muscles' share Σ_j r_ij F_j a_j of it.
  Table momentTarget, muscleMoment;
  std::vector<model::CoordinateId> coordinates;  ///< the constrained (free) coordinates
  std::vector<StaticOptimizationFrame> frames;
  std::vector<double> muscleWeight;  ///< w_j of the objective, per muscle
};

/// Static optimisation at every frame of a prepared trial (with inverse dynamics and muscle paths).
/// Numerical trouble is reported per frame, not thrown.
StaticOptimizationResult solveStaticOptimization(const model::Model& model, const mechanics::Trial& trial,
                                                 const StaticOptimizationSettings& settings);

/// prepareTrial(coordinates, loads, settings.trial), then solveStaticOptimization. Throws InputError
/// as prepareTrial does.
StaticOptimizationResult runStaticOptimizationTrial(const model::Model& model, const Table& coordinates,
                                                    const mechanics::ExternalLoadSet* loads,
                                                    const StaticOptimizationSettings& settings);

/// The free secondary coordinates of the model's knees: free (not locked, coupler-dependent or
/// prescribed) coordinates of a joint whose name holds "pf" or "patell" (the patellofemoral
/// joint), and of a joint whose name holds "knee" all but its first free one (flexion). Static
/// optimisation makes muscles alone carry their generalized forces, which in a knee ligaments and
/// contact carry: its result on such a model is not meaningful (lenhart2015 12-DoF: vasti
/// activation 0, 791 N of knee_ty reserve).
std::vector<std::string> freeSecondaryKneeCoordinates(const model::Model& model);

}  // namespace myoknee::solve
