#include "myoknee/solve/comak.h"

#include "myoknee/error.h"
#include "myoknee/solve/comak_frame_solver.h"
#include "myoknee/solve/comak_problem.h"

#include <fmt/format.h>

#include <algorithm>

namespace myoknee::solve {

int ComakResult::unconverged() const {
  return static_cast<int>(std::count_if(frames.begin(), frames.end(), [](const ComakFrameReport& f) { return !f.converged(); }));
}

namespace {

using detail::ComakFrameSolver;
using detail::ComakProblem;

/// The result before the first frame: the problem's classes and actuators, the trial's coordinates
/// and speeds (the secondary ones replaced frame by frame), zero activations and forces.
ComakResult makeResult(const ComakProblem& p, const mechanics::Trial& trial, const ComakSettings& settings) {
  ComakResult out;
  out.primary = p.primary;
  out.secondary = p.secondary;
  out.rows = p.rows;
  out.muscles = p.muscles;
  out.reserves = p.reserves;
  out.time = trial.time;
  out.q = trial.q;
  out.qdot = trial.qdot;
  const int nf = trial.frames(), nm = p.nm(), nr = p.nr();
  out.activation = Eigen::MatrixXd::Zero(nf, nm + nr);
  out.force = Eigen::MatrixXd::Zero(nf, nm + nr);
  if (settings.activationDynamics.enabled) out.excitation = Eigen::MatrixXd::Zero(nf, nm);
  out.frames.resize(static_cast<size_t>(nf));
  return out;
}

/// Settles the secondary coordinates x at the first frame: static equilibrium with muscle forces
/// settleActivation·Fmax, no external loads, zero speeds and accelerations (COMAK's settle
/// simulation comes to rest there). Writes data's q, q̇, q̈, out.settle and, when the settle does
/// not converge, a warning (its last iterate is used).
void settleFirstFrame(const model::Model& model, const mechanics::Trial& trial, const ComakProblem& p, const ComakSettings& settings,
                      model::Data& data, Eigen::VectorXd& x, ComakResult& out) {
  data.q = trial.q.row(0).transpose();
  data.qdot.setZero();
  data.qddot.setZero();
  mechanics::EquilibriumOptions eo;
  eo.secondary = p.secondary;
  eo.residual = settings.forces;
  mechanics::EquilibriumWorkspace ews(model, eo);
  mechanics::EquilibriumLoads sl;
  sl.tension = Eigen::VectorXd::Zero(model.numMuscles());
  for (model::MuscleId j : p.muscles) sl.tension[j.value] = settings.settleActivation * model.muscle(j).parameters.maxIsometricForce;
  out.settle = mechanics::solveKneeEquilibrium(model, data, sl, eo, ews);
  if (!out.settle.converged())
    out.warnings.push_back(fmt::format("the settle at the first frame did not converge ({}, residual {:.3g}): its last iterate "
                                       "starts the first frame", mechanics::toString(out.settle.status), out.settle.residualNorm));
  for (int i = 0; i < p.ns(); ++i) x[i] = data.q[p.secondary[static_cast<size_t>(i)].value];
}

/// Δt before frame f (the first frame's: the next interval; a single frame: 0.01 s).
double frameInterval(const mechanics::Trial& trial, int f) {
  const std::vector<double>& t = trial.time;
  if (trial.frames() < 2) return 0.01;
  return f > 0 ? t[static_cast<size_t>(f)] - t[static_cast<size_t>(f - 1)] : t[1] - t[0];
}

/// A frame's start and its best attempt so far (buffers sized once).
struct AttemptBuffers {
  Eigen::VectorXd xStart, actStart, xBest, actBest;
};

/// Frame f solved by `solver`, then, while no attempt has converged, from the same start (x, act
/// on entry) with μ times each of settings.retryProximalFactors. The best attempt (converged, or
/// the smallest ü error) is left in x and act, and its report returned with the counts of all
/// attempts. Ends the frame (ComakFrameSolver::finishFrame) at that attempt.
ComakFrameReport solveWithRetries(ComakFrameSolver& solver, model::Data& data, const mechanics::Trial& trial, const ComakSettings& settings,
                                  int f, double dt, const Eigen::VectorXd& xPrevious, Eigen::VectorXd& x, Eigen::VectorXd& act,
                                  AttemptBuffers& buf) {
  buf.xStart = x;
  buf.actStart = act;
  ComakFrameReport best = solver.solve(data, trial, f, dt, xPrevious, x, act);
  bool lastKept = true;
  for (size_t k = 0; k < settings.retryProximalFactors.size() && !best.converged(); ++k) {
    if (lastKept) buf.xBest = x, buf.actBest = act;
    x = buf.xStart;
    act = buf.actStart;
    solver.setProximalWeight(settings.proximalWeight * settings.retryProximalFactors[k]);
    const ComakFrameReport retry = solver.solve(data, trial, f, dt, xPrevious, x, act);
    const auto udot = [](const ComakFrameReport& r) { return std::max(r.maxPrimaryUdotError, r.maxSecondaryUdotError); };
    lastKept = retry.converged() || udot(retry) <= udot(best);
    const ComakFrameReport counts = best;
    if (lastKept) best = retry;
    best.attempts = counts.attempts + 1;
    best.iterations = counts.iterations + retry.iterations;
    best.residualEvaluations = counts.residualEvaluations + retry.residualEvaluations;
    best.jacobianEvaluations = counts.jacobianEvaluations + retry.jacobianEvaluations;
    best.qpIterations = counts.qpIterations + retry.qpIterations;
  }
  if (!lastKept) x = buf.xBest, act = buf.actBest;
  solver.setProximalWeight(settings.proximalWeight);
  solver.finishFrame(data, f, x, act, !lastKept);
  return best;
}

/// Writes frame f's solution into `out`: the secondary coordinates and their speeds, the muscles'
/// activations and forces (and excitations), the reserves' controls and generalized forces.
void recordFrame(const model::Model& model, const ComakProblem& p, const ComakFrameSolver& solver, int f, double dt,
                 const Eigen::VectorXd& x, const Eigen::VectorXd& xPrevious, const Eigen::VectorXd& act, ComakResult& out) {
  const int nm = p.nm();
  for (int i = 0; i < p.ns(); ++i) {
    const int c = p.secondary[static_cast<size_t>(i)].value;
    out.q(f, c) = x[i];
    out.qdot(f, c) = (x[i] - xPrevious[i]) / dt;
  }
  for (int j = 0; j < nm; ++j) {
    const double a = solver.activation()[j];
    out.activation(f, j) = a;
    out.force(f, j) = a * solver.perActivation()[j] + solver.passive()[j];
    if (out.excitation.size() > 0) out.excitation(f, j) = act[j];
  }
  for (int k = 0; k < p.nr(); ++k) {
    out.activation(f, nm + k) = act[nm + k];
    out.force(f, nm + k) = act[nm + k] * model.actuator(p.reserve(k)).optimalForce;
  }
}

}  // namespace

ComakResult solveComak(const model::Model& model, const mechanics::Trial& trial, const ComakSettings& settings,
                       const ComakProgress& progress) {
  if (trial.frames() < 1) throw InputError(inputMessage("COMAK", "trial", "at least one frame"));
  const ComakProblem p = detail::buildComakProblem(model, trial, settings);
  ComakResult out = makeResult(p, trial, settings);
  const int nf = trial.frames(), nm = p.nm(), nr = p.nr(), ns = p.ns();

  model::Data data(model);
  Eigen::VectorXd x(ns), xPrevious(ns), xBefore(ns), act = Eigen::VectorXd::Zero(nm + nr);
  AttemptBuffers buf{Eigen::VectorXd(ns), Eigen::VectorXd(nm + nr), Eigen::VectorXd(ns), Eigen::VectorXd(nm + nr)};
  for (int i = 0; i < ns; ++i) x[i] = trial.q(0, p.secondary[static_cast<size_t>(i)].value);
  act.head(nm).setConstant(settings.initialActivation);
  if (settings.settle) settleFirstFrame(model, trial, p, settings, data, x, out);
  xPrevious = x;
  xBefore = x;

  ComakFrameSolver solver(model, p, settings);
  for (int f = 0; f < nf; ++f) {
    const double dt = frameInterval(trial, f);
    // Start: the previous frame extrapolated at its speed.
    if (f > 0) x = xPrevious + (xPrevious - xBefore);
    data.q = trial.q.row(f).transpose();
    data.qdot = trial.qdot.row(f).transpose();
    data.qddot = trial.qddot.row(f).transpose();
    const ComakFrameReport rep = solveWithRetries(solver, data, trial, settings, f, dt, xPrevious, x, act, buf);
    recordFrame(model, p, solver, f, dt, x, xPrevious, act, out);
    out.frames[static_cast<size_t>(f)] = rep;
    if (progress) progress(rep, f, nf);
    xBefore = xPrevious;
    xPrevious = x;
  }
  return out;
}

}  // namespace myoknee::solve
