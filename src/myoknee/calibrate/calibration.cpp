#include "myoknee/calibrate/calibration.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "myoknee/error.h"
#include "myoknee/version.h"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>

namespace myoknee::calibrate {

const char* mtuParameterName(MtuParameterKind k) {
  switch (k) {
    case MtuParameterKind::c1: return "c1";
    case MtuParameterKind::c2: return "c2";
    case MtuParameterKind::shapeFactor: return "shapeFactor";
    case MtuParameterKind::optimalFibreLength: return "optimalFibreLength";
    case MtuParameterKind::tendonSlackLength: return "tendonSlackLength";
    case MtuParameterKind::strengthCoefficient: return "strengthCoefficient";
  }
  return "";
}

double getMtuParameter(const CalibratedMtu& m, MtuParameterKind k) {
  switch (k) {
    case MtuParameterKind::c1: return m.p.c1;
    case MtuParameterKind::c2: return m.p.c2;
    case MtuParameterKind::shapeFactor: return m.p.shapeFactor;
    case MtuParameterKind::optimalFibreLength: return m.p.mtu.optimalFibreLength;
    case MtuParameterKind::tendonSlackLength: return m.p.mtu.tendonSlackLength;
    case MtuParameterKind::strengthCoefficient: return m.p.mtu.strengthCoefficient;
  }
  return 0;
}

void setMtuParameter(CalibratedMtu& m, MtuParameterKind k, double v) {
  switch (k) {
    case MtuParameterKind::c1: m.p.c1 = v; break;
    case MtuParameterKind::c2: m.p.c2 = v; break;
    case MtuParameterKind::shapeFactor: m.p.shapeFactor = v; break;
    case MtuParameterKind::optimalFibreLength: m.p.mtu.optimalFibreLength = v; break;
    case MtuParameterKind::tendonSlackLength: m.p.mtu.tendonSlackLength = v; break;
    case MtuParameterKind::strengthCoefficient: m.p.mtu.strengthCoefficient = v; break;
  }
}

Eigen::VectorXd startCoordinates(const CalibrationProblem& problem) {
  Eigen::VectorXd x(static_cast<Eigen::Index>(problem.parameters.size()));
  for (std::size_t i = 0; i < problem.parameters.size(); ++i) {
    const auto& p = problem.parameters[i];
    // A group's value is read from its first member (CEINMS).
    x[static_cast<Eigen::Index>(i)] = p.relative ? 1.0 : getMtuParameter(problem.start[static_cast<std::size_t>(p.muscles.front())], p.kind);
  }
  return x;
}

void applyCoordinates(const CalibrationProblem& problem, const Eigen::VectorXd& x, std::vector<CalibratedMtu>& mtus) {
  mtus = problem.start;
  for (std::size_t i = 0; i < problem.parameters.size(); ++i) {
    const auto& p = problem.parameters[i];
    const double v = x[static_cast<Eigen::Index>(i)];
    for (int j : p.muscles) {
      auto& m = mtus[static_cast<std::size_t>(j)];
      setMtuParameter(m, p.kind, p.relative ? v * getMtuParameter(problem.start[static_cast<std::size_t>(j)], p.kind) : v);
    }
  }
}

namespace {
bool sameSimulation(const muscle::OpenLoopMtuParameters& a, const muscle::OpenLoopMtuParameters& b) {
  return a.c1 == b.c1 && a.c2 == b.c2 && a.shapeFactor == b.shapeFactor &&
         a.mtu.optimalFibreLength == b.mtu.optimalFibreLength && a.mtu.tendonSlackLength == b.mtu.tendonSlackLength &&
         a.mtu.pennationAngleAtOptimal == b.mtu.pennationAngleAtOptimal &&
         a.mtu.maxIsometricForce == b.mtu.maxIsometricForce &&
         a.mtu.maxContractionVelocity == b.mtu.maxContractionVelocity && a.mtu.damping == b.mtu.damping &&
         a.mtu.percentageChange == b.mtu.percentageChange;
}
}  // namespace

CalibrationObjective::CalibrationObjective(const CalibrationProblem& problem, bool caching)
    : problem_(problem), caching_(caching) {
  const std::size_t nm = problem.start.size();
  const auto nd = static_cast<Eigen::Index>(problem.dofs.size());
  if (problem.trials.empty()) throw InputError("calibration: no trials");
  if (!problem.contact.empty() && problem.contact.size() != problem.trials.size())
    throw InputError("calibration: the contact-force maps must be one per trial");
  cached_.resize(nm);
  valid_.assign(nm, 0);
  for (std::size_t t = 0; t < problem.trials.size(); ++t) {
    const muscle::OpenLoopTrial& tr = problem.trials[t];
    const long nf = tr.frames();
    if (nf < 2) throw InputError(inputMessage(tr.name, "", "a calibration trial needs at least 2 frames"));
    unitForce_.emplace_back(Eigen::MatrixXd::Zero(nf, static_cast<Eigen::Index>(nm)));
    penalty_.emplace_back(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(nm)));
    moments_.emplace_back(Eigen::MatrixXd::Zero(nf, nd));
    Eigen::VectorXd var(nd);
    std::vector<std::vector<int>> dm(static_cast<std::size_t>(nd));
    for (Eigen::Index k = 0; k < nd; ++k) {
      const Eigen::VectorXd col = tr.idMoment.col(k);
      const double mean = col.mean();
      var[k] = (col.array() - mean).square().sum() / static_cast<double>(nf - 1);
      if (!(var[k] > 0) || !std::isfinite(var[k]))
        throw InputError(inputMessage(tr.name, "DoF " + problem.dofs[static_cast<std::size_t>(k)],
                                      "the inverse-dynamics moment is constant over the trial (variance 0), so the "
                                      "variance-normalised torque error is undefined; leave this DoF out of the step"));
      for (std::size_t j = 0; j < nm; ++j)
        if (tr.momentArm[static_cast<std::size_t>(k)].col(static_cast<Eigen::Index>(j)).cwiseAbs().maxCoeff() > 0)
          dm[static_cast<std::size_t>(k)].push_back(static_cast<int>(j));
    }
    variance_.push_back(var);
    dofMuscles_.push_back(std::move(dm));
  }
  ws_.resize(problem.trials.size());
  for (std::size_t t = 0; t < problem.trials.size(); ++t) ws_[t].reserve(problem.trials[t].frames());
  changed_.reserve(nm);
  sse_ = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(problem.trials.size()), nd);
  peakMedial_.assign(problem.trials.size(), 0.0);
  peakLateral_.assign(problem.trials.size(), 0.0);
}

double proximalTerm(const CalibrationProblem& problem, const Eigen::VectorXd& x) {
  if (problem.proximalCentre.size() == 0) return 0;
  double sum = 0;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const CalibrationParameter& p = problem.parameters[static_cast<std::size_t>(i)];
    const double d = (x[i] - problem.proximalCentre[i]) / (p.upper - p.lower);
    sum += d * d;
  }
  return problem.proximalWeight * sum;
}

double CalibrationObjective::operator()(const Eigen::VectorXd& x) {
  applyCoordinates(problem_, x, mtus_);
  return compute(mtus_, nullptr) + proximalTerm(problem_, x);
}

CalibrationTerms CalibrationObjective::evaluate(const std::vector<CalibratedMtu>& mtus) {
  CalibrationTerms t;
  compute(mtus, &t);
  return t;
}

double CalibrationObjective::compute(const std::vector<CalibratedMtu>& mtus, CalibrationTerms* terms) {
  const std::size_t nm = mtus.size();
  const std::size_t nt = problem_.trials.size();
  const auto nd = static_cast<Eigen::Index>(problem_.dofs.size());
  changed_.clear();
  for (std::size_t j = 0; j < nm; ++j)
    if (!(caching_ && valid_[j] && sameSimulation(cached_[j], mtus[j].p))) changed_.push_back(static_cast<int>(j));

  // Per trial, independently: re-simulate the changed MTUs, then the moments' squared errors and
  // the contact peaks.
  auto trialWork = [&](std::size_t t) {
    const muscle::OpenLoopTrial& tr = problem_.trials[t];
    for (int j : changed_) {
      muscle::OpenLoopMtuOutput out;
      out.unitForce = unitForce_[t].col(j).data();
      penalty_[t][j] = muscle::simulateOpenLoopMtu(problem_.curves, mtus[static_cast<std::size_t>(j)].p, tr, j, ws_[t], out);
    }
    for (Eigen::Index k = 0; k < nd; ++k) {
      auto tau = moments_[t].col(k);
      tau.setZero();
      const Eigen::MatrixXd& r = tr.momentArm[static_cast<std::size_t>(k)];
      for (int j : dofMuscles_[t][static_cast<std::size_t>(k)])
        tau += (mtus[static_cast<std::size_t>(j)].p.mtu.strengthCoefficient) * r.col(j).cwiseProduct(unitForce_[t].col(j));
      sse_(static_cast<Eigen::Index>(t), k) = (tr.idMoment.col(k) - tau).squaredNorm();
    }
    if (!problem_.contact.empty()) {
      const ContactForceMap& c = problem_.contact[t];
      double peakMed = -1e300, peakLat = -1e300;
      for (Eigen::Index f = 0; f < tr.frames(); ++f) {
        double med = c.medialOffset[f], lat = c.lateralOffset[f];
        for (std::size_t j = 0; j < nm; ++j) {
          const double F = mtus[j].p.mtu.strengthCoefficient * unitForce_[t](f, static_cast<Eigen::Index>(j));
          med += c.medialGain(f, static_cast<Eigen::Index>(j)) * F;
          lat += c.lateralGain(f, static_cast<Eigen::Index>(j)) * F;
        }
        peakMed = std::max(peakMed, med);
        peakLat = std::max(peakLat, lat);
      }
      peakMedial_[t] = peakMed;
      peakLateral_[t] = peakLat;
    }
  };
  if (nt > 1)
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nt, 1),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                        for (std::size_t t = range.begin(); t != range.end(); ++t) trialWork(t);
                      },
                      tbb::simple_partitioner());
  else
    trialWork(0);
  simulations_ += static_cast<long>(changed_.size() * nt);
  for (int j : changed_) {
    cached_[static_cast<std::size_t>(j)] = mtus[static_cast<std::size_t>(j)].p;
    valid_[static_cast<std::size_t>(j)] = 1;
  }

  // The parts, added in trial and DoF order.
  if (terms) {
    terms->rmse.assign(nt, Eigen::VectorXd::Zero(nd));
    terms->peakMedial.assign(nt, 0.0);
    terms->peakLateral.assign(nt, 0.0);
  }
  double torqueTerm = 0, penaltyTerm = 0, contactTerm = 0;
  for (std::size_t t = 0; t < nt; ++t) {
    const Eigen::Index nf = problem_.trials[t].frames();
    const double P = penalty_[t].sum();
    double trialTorque = 0;
    for (Eigen::Index k = 0; k < nd; ++k) {
      const double sse = sse_(static_cast<Eigen::Index>(t), k);
      if (terms) terms->rmse[t][k] = std::sqrt(sse / static_cast<double>(nf));
      if (problem_.form == CalibrationObjectiveForm::ceinms) {
        torqueTerm += sse / variance_[t][k] / static_cast<double>(nf);
        penaltyTerm += P / static_cast<double>(nf);
      } else {
        trialTorque += sse / static_cast<double>(nf);
      }
    }
    if (problem_.form == CalibrationObjectiveForm::seed) torqueTerm += trialTorque / static_cast<double>(nd) / static_cast<double>(nt);
    if (!problem_.contact.empty()) {
      const double scale = problem_.form == CalibrationObjectiveForm::seed ? 1.0 / static_cast<double>(nt) : 1.0;
      contactTerm += scale * (problem_.medialWeight * peakMedial_[t] + problem_.lateralWeight * peakLateral_[t]);
      if (terms) terms->peakMedial[t] = peakMedial_[t], terms->peakLateral[t] = peakLateral_[t];
    }
  }
  const double f = torqueTerm + penaltyTerm + contactTerm;
  if (terms) {
    terms->objective = f;
    terms->torqueTerm = torqueTerm;
    terms->penaltyTerm = penaltyTerm;
    terms->contactTerm = contactTerm;
  }
  return f;
}

namespace {
/// A calibration whose objective is not finite has nothing to compare: it stops (InputError) rather
/// than report "objective inf → inf" and write a subject.
void requireFiniteObjective(const CalibrationTerms& t, const char* where) {
  if (!std::isfinite(t.objective))
    throw InputError(fmt::format("calibration: the objective {} is not finite ({}: torque term {}, penalty term {}, contact term {}); a muscle "
                                 "parameter outside its physical range, or trial data the muscles cannot follow",
                                 where, t.objective, t.torqueTerm, t.penaltyTerm, t.contactTerm));
}
}  // namespace

CalibrationResult calibrate(const CalibrationProblem& problem, const SimulatedAnnealingSettings& settings,
                            const CalibrationProgress& progress, const Eigen::VectorXd* from) {
  const auto n = static_cast<Eigen::Index>(problem.parameters.size());
  Eigen::VectorXd lower(n), upper(n);
  for (Eigen::Index i = 0; i < n; ++i) lower[i] = problem.parameters[static_cast<std::size_t>(i)].lower, upper[i] = problem.parameters[static_cast<std::size_t>(i)].upper;
  if (problem.proximalCentre.size() != 0 && problem.proximalCentre.size() != n)
    throw std::invalid_argument("calibrate: a proximal centre of another problem");
  CalibrationObjective objective(problem, true);
  CalibrationResult r;
  r.before = objective.evaluate(problem.start);  // the model's values: no proximal term
  requireFiniteObjective(r.before, "at the subject's starting parameters");
  const auto t0 = std::chrono::steady_clock::now();
  if (from && from->size() != n) throw std::invalid_argument("calibrate: starting coordinates of another problem");
  const Eigen::VectorXd x0 = from ? from->cwiseMax(lower).cwiseMin(upper) : startCoordinates(problem);
  r.sa = simulatedAnnealing([&](const Eigen::VectorXd& x) { return objective(x); }, x0, lower, upper,
                            settings, [&](const SimulatedAnnealingResult& s) {
                              r.history.emplace_back(s.evaluations, s.f);
                              if (progress) progress(s.stages, s.evaluations, s.f);
                            });
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  applyCoordinates(problem, r.sa.x, r.calibrated);
  r.after = objective.evaluate(r.calibrated);
  r.after.proximalTerm = proximalTerm(problem, r.sa.x);
  r.after.objective += r.after.proximalTerm;
  requireFiniteObjective(r.after, "at the calibrated parameters");
  for (Eigen::Index i = 0; i < n; ++i) {
    const double tol = 1e-3 * (upper[i] - lower[i]);  // within 0.1 % of the range
    if (r.sa.x[i] <= lower[i] + tol || r.sa.x[i] >= upper[i] - tol) r.atBounds.push_back(problem.parameters[static_cast<std::size_t>(i)].label);
  }
  return r;
}

std::string calibrationReport(const std::string& title, const CalibrationProblem& problem, const CalibrationResult& r) {
  std::string text = fmt::format("# {}\n# written by {}\nobjective {:.6f} -> {:.6f}; {} evaluations, {} stages, {}; {:.2f} s\n", title, writtenBy(),
                                 r.before.objective, r.after.objective, r.sa.evaluations, r.sa.stages,
                                 r.sa.converged ? "converged" : "evaluation budget spent", r.seconds);
  if (problem.proximalCentre.size() != 0)
    text += fmt::format("# proximal term (weight {:.6g} per squared range, centred on the previous optimum; in the objective "
                        "after, not before): {:.6f}\n", problem.proximalWeight, r.after.proximalTerm);
  text += "# objective over evaluations (after each stage)\n";
  for (const auto& [e, f] : r.history) text += fmt::format("{}\t{:.6f}\n", e, f);
  text += "# moment RMSE per trial and DoF [N m]: before\tafter\n";
  for (std::size_t t = 0; t < problem.trials.size(); ++t)
    for (std::size_t k = 0; k < problem.dofs.size(); ++k)
      text += fmt::format("{}\t{}\t{:.4f}\t{:.4f}\n", problem.trials[t].name, problem.dofs[k], r.before.rmse[t][static_cast<Eigen::Index>(k)],
                          r.after.rmse[t][static_cast<Eigen::Index>(k)]);
  if (!problem.contact.empty()) {
    text += "# tibiofemoral contact-force peaks per trial [N]: medial before\tafter\tlateral before\tafter\n";
    for (std::size_t t = 0; t < problem.trials.size(); ++t)
      text += fmt::format("{}\t{:.1f}\t{:.1f}\t{:.1f}\t{:.1f}\n", problem.trials[t].name, r.before.peakMedial[t], r.after.peakMedial[t],
                          r.before.peakLateral[t], r.after.peakLateral[t]);
  }
  text += "# parameter\tbefore\tafter\n";
  for (std::size_t i = 0; i < problem.parameters.size(); ++i) {
    const auto& q = problem.parameters[i];
    const auto j = static_cast<std::size_t>(q.muscles.front());
    text += fmt::format("{}\t{:.6g}\t{:.6g}\n", q.label, getMtuParameter(problem.start[j], q.kind), getMtuParameter(r.calibrated[j], q.kind));
  }
  text += fmt::format("# {} coordinates end within 0.1 % of a bound\n", r.atBounds.size());
  for (const auto& b : r.atBounds) text += b + "\n";
  return text;
}

}  // namespace myoknee::calibrate
