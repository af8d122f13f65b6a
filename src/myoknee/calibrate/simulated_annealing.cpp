#include "myoknee/calibrate/simulated_annealing.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace myoknee::calibrate {

SimulatedAnnealingResult simulatedAnnealing(const Objective& f, const Eigen::VectorXd& x0, const Eigen::VectorXd& lower,
                                            const Eigen::VectorXd& upper, const SimulatedAnnealingSettings& s,
                                            const StageObserver& onStage) {
  const Eigen::Index n = x0.size();
  assert(lower.size() == n && upper.size() == n);
  for (Eigen::Index k = 0; k < n; ++k) assert(lower[k] < upper[k]);
  std::mt19937_64 rng(s.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);

  SimulatedAnnealingResult r;
  Eigen::VectorXd x = x0.cwiseMax(lower).cwiseMin(upper);
  Eigen::VectorXd v = 0.5 * (upper - lower);  // initial steps: half the range
  Eigen::VectorXd trial = x;
  std::vector<long> accepted(static_cast<size_t>(n), 0);
  double fx = f(x);
  r.evaluations = 1;
  r.x = x;
  r.f = fx;
  const int history = std::max(1, s.noEpsilon);
  std::vector<double> latest(static_cast<size_t>(history), std::numeric_limits<double>::infinity());
  double T = s.T;

  // The budget counts every evaluation, the first included. An exact budget is checked after each
  // one (as Goffe's SIMANN does): a stage of NT·NS·n evaluations is cut short when it is spent.
  // CEINMS's rule checks it at the end of each stage only.
  const bool exact = s.budget == SimulatedAnnealingSettings::Budget::exact;
  const long perStage = static_cast<long>(s.NT) * s.NS * static_cast<long>(n);
  bool spent = exact && r.evaluations >= s.maxNoEval;
  while (!spent) {
    long inStage = 0;
    for (int m = 0; m < s.NT && !spent; ++m) {
      for (int j = 0; j < s.NS && !spent; ++j) {
        for (Eigen::Index k = 0; k < n && !spent; ++k) {
          trial = x;
          trial[k] = x[k] + (2 * unit(rng) - 1) * v[k];
          if (trial[k] < lower[k] || trial[k] > upper[k]) trial[k] = lower[k] + unit(rng) * (upper[k] - lower[k]);
          const double ft = f(trial);
          ++r.evaluations;
          ++inStage;
          spent = exact && r.evaluations >= s.maxNoEval;
          // Metropolis: downhill always, uphill with probability exp(−Δf/T).
          const bool accept = ft <= fx || (T > 0 && unit(rng) < std::exp((fx - ft) / T));
          if (accept) {
            x[k] = trial[k];
            fx = ft;
            ++accepted[static_cast<size_t>(k)];
            if (ft < r.f) r.f = ft, r.x = x;
          }
        }
      }
      // Step adaptation (Corana et al. 1987, c = 2), from the acceptance ratio of the NS sweeps.
      for (Eigen::Index k = 0; k < n; ++k) {
        const double rho = static_cast<double>(accepted[static_cast<size_t>(k)]) / s.NS;
        if (rho > 0.6) v[k] *= 1 + 2 * (rho - 0.6) / 0.4;
        else if (rho < 0.4) v[k] /= 1 + 2 * (0.4 - rho) / 0.4;
        v[k] = std::min(v[k], upper[k] - lower[k]);
        accepted[static_cast<size_t>(k)] = 0;
      }
    }
    ++r.stages;
    if (onStage) onStage(r);
    if (inStage < perStage) break;  // the budget ended the stage early: no termination test on part of a stage
    // Termination: the stage's final value agrees with the last noEpsilon ones and with the best.
    std::rotate(latest.rbegin(), latest.rbegin() + 1, latest.rend());
    latest[0] = fx;
    bool done = true;
    for (double fl : latest) done = done && std::abs(fl - r.f) <= s.epsilon;
    if (done) {
      r.converged = true;
      break;
    }
    if (spent || r.evaluations >= s.maxNoEval) break;
    T *= s.rt;
    x = r.x;  // the next stage starts from the best point
    fx = r.f;
  }
  return r;
}

}  // namespace myoknee::calibrate
