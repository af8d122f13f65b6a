// Simulated annealing for bound-constrained minimisation, as Corana et al. (1987, ACM TOMS
// 13:262–280) and Goffe, Ferrier & Rogers (1994, J Econometrics 60:65–99) describe it and CEINMS
// uses it for calibration and for its hybrid per-frame solution (../shared/specs/ceinms.md §5):
//
//   repeat (temperature stages) {
//     repeat NT times { repeat NS times { for each coordinate k:
//         x′ = x, x′_k = x_k + r·v_k (r ~ U[−1, 1]); out of bounds → x′_k ~ U[lb_k, ub_k];
//         accept if f′ ≤ f, else with probability exp((f − f′)/T) (Metropolis); keep the best }
//       adapt each step v_k from its acceptance ratio ρ = n_k/NS (real division; CEINMS's hybrid
//       solver divides integers, a bug not copied): ρ > 0.6 → v_k·(1 + 2(ρ − 0.6)/0.4),
//       ρ < 0.4 → v_k/(1 + 2(0.4 − ρ)/0.4), capped at ub_k − lb_k }
//     stop when the last noEpsilon stage values and the best differ by ≤ ε;
//     T ← rt·T; restart the stage from the best point }
//   and stop once maxNoEval evaluations are spent: with Budget::endOfStage (CEINMS's rule, for a
//   CEINMS calibration XML's maxNoEval and CEINMS's default) at the end of the stage in which it
//   is spent, so up to a stage of NT·NS·n evaluations more; with Budget::exact (a budget given to
//   myoknee: `calibrate --max-evaluations`, a study's calibration_evaluations) after the evaluation
//   that spends it, as Goffe's SIMANN does (`--max-evaluations 300` on 147 parameters ran 11,026
//   under CEINMS's rule).
//
// The random numbers come from a seeded std::mt19937_64, so a run is reproducible. Generic: the
// objective is any callable; the calibration reuses it.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <functional>

namespace myoknee::calibrate {

/// CEINMS's names (calibration.xsd `simulatedAnnealing`), with its per-frame hybrid defaults.
struct SimulatedAnnealingSettings {
  int noEpsilon = 4;         ///< stages whose values must agree for termination
  double rt = 0.3;           ///< temperature reduction factor per stage
  double T = 20;             ///< initial temperature (objective units)
  int NS = 15;               ///< sweeps between step adaptations
  int NT = 5;                ///< step adaptations per temperature
  double epsilon = 1e-3;     ///< termination tolerance on the objective
  long maxNoEval = 200000;   ///< evaluation budget, the first evaluation included
  /// When the budget is checked: at the end of a temperature stage (CEINMS), or after every
  /// evaluation (exact: never exceeded).
  enum class Budget { endOfStage, exact } budget = Budget::endOfStage;
  std::uint64_t seed = 1;    ///< random seed (CEINMS: srand(1))
};

struct SimulatedAnnealingResult {
  Eigen::VectorXd x;         ///< best point found
  double f = 0;              ///< objective there
  long evaluations = 0;
  int stages = 0;            ///< temperature stages run
  bool converged = false;    ///< terminated by the ε test (false: evaluation budget spent)
};

using Objective = std::function<double(const Eigen::VectorXd&)>;
/// Called after each temperature stage with the result so far (best x, f, evaluations, stages).
using StageObserver = std::function<void(const SimulatedAnnealingResult&)>;

/// Minimises f over lower ≤ x ≤ upper from x0 (clamped into the bounds). Every lower_k < upper_k
/// is required (asserted).
SimulatedAnnealingResult simulatedAnnealing(const Objective& f, const Eigen::VectorXd& x0, const Eigen::VectorXd& lower,
                                            const Eigen::VectorXd& upper, const SimulatedAnnealingSettings& settings,
                                            const StageObserver& onStage = {});

}  // namespace myoknee::calibrate
