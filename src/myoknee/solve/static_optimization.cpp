#include "myoknee/solve/static_optimization.h"

#include "myoknee/error.h"
#include "myoknee/io/opensim_labels.h"
#include "myoknee/muscle/millard_curves.h"
#include "myoknee/muscle/rigid_tendon.h"

#include <algorithm>
#include <cctype>
#include <cmath>

namespace myoknee::solve {

namespace {

/// The trial's QP: variables are the muscle activations, then the controls of the actuators that
/// act on a free coordinate; one equality per free coordinate. The weights, bounds and actuator
/// columns are set once; the muscle columns and τ per frame.
struct Problem {
  int muscles = 0, rows = 0;
  std::vector<int> actuator;     ///< per actuator variable: its index in model.actuators()
  std::vector<int> actuatorRow;  ///< per actuator variable: its free-coordinate row
  QPProblem qp;
  Eigen::VectorXd residual, muscleMoment;  ///< per-frame workspaces (rows)
  int variables() const { return muscles + static_cast<int>(actuator.size()); }
};

/// w_j = 1, or the volumes Fmax·l0 over their mean (force-producing muscles only).
std::vector<double> muscleWeights(const model::Model& model, bool volumeWeighted) {
  const auto& muscles = model.muscles();
  std::vector<double> w(muscles.size(), 1.0);
  if (!volumeWeighted) return w;
  double sum = 0;
  int count = 0;
  for (const model::Muscle& mu : muscles)
    if (mu.appliesForce) sum += mu.parameters.maxIsometricForce * mu.parameters.optimalFibreLength, ++count;
  const double mean = count > 0 ? sum / count : 1.0;
  for (size_t j = 0; j < muscles.size(); ++j)
    if (muscles[j].appliesForce && mean > 0) w[j] = muscles[j].parameters.maxIsometricForce * muscles[j].parameters.optimalFibreLength / mean;
  return w;
}

Problem buildProblem(const model::Model& model, const mechanics::Trial& trial, const StaticOptimizationSettings& s,
                     const std::vector<double>& weight) {
  Problem p;
  p.muscles = static_cast<int>(model.muscles().size());
  p.rows = static_cast<int>(trial.freeCoordinates.size());
  for (size_t a = 0; a < model.actuators().size(); ++a) {
    const int r = trial.freeRow[static_cast<size_t>(model.actuators()[a].coordinate.value)];
    if (r < 0) continue;
    p.actuator.push_back(static_cast<int>(a));
    p.actuatorRow.push_back(r);
  }
  const int n = p.variables();
  p.qp.H = Eigen::MatrixXd::Identity(n, n);
  p.qp.g = Eigen::VectorXd::Zero(n);
  p.qp.A = Eigen::MatrixXd::Zero(p.rows, n);
  p.qp.b = Eigen::VectorXd::Zero(p.rows);
  p.qp.lower.resize(n);
  p.qp.upper.resize(n);
  p.residual.resize(p.rows);
  p.muscleMoment.resize(p.rows);
  for (int j = 0; j < p.muscles; ++j) {
    const bool on = model.muscles()[static_cast<size_t>(j)].appliesForce;
    p.qp.H(j, j) = weight[static_cast<size_t>(j)];
    p.qp.lower[j] = on ? s.minActivation : 0.0;
    p.qp.upper[j] = on ? s.maxActivation : 0.0;
  }
  for (size_t k = 0; k < p.actuator.size(); ++k) {
    const model::CoordinateActuator& act = model.actuators()[static_cast<size_t>(p.actuator[k])];
    const int v = p.muscles + static_cast<int>(k);
    p.qp.lower[v] = act.minControl;
    p.qp.upper[v] = act.maxControl;
    p.qp.A(p.actuatorRow[k], v) = act.optimalForce;
  }
  return p;
}

/// Per-frame muscle force per activation (and passive force) from the rigid-tendon muscle.
struct MuscleForces {
  std::vector<muscle::MillardCurves> curves;
  std::vector<muscle::RigidTendonMuscle> params;
  Eigen::VectorXd active, passive;
};

MuscleForces makeMuscleForces(const model::Model& model) {
  MuscleForces m;
  for (const model::Muscle& mu : model.muscles()) {
    m.curves.push_back(muscle::buildMillardCurves(mu.curveParameters, mu.name));
    m.params.push_back(muscle::rigidTendonMuscle(mu));
  }
  m.active.resize(static_cast<Eigen::Index>(model.muscles().size()));
  m.passive.resize(m.active.size());
  return m;
}

void calcMuscleForces(const model::Model& model, const mechanics::Trial& trial, int f, MuscleForceConvention convention,
                      MuscleForces& m) {
  const bool noCos = convention == MuscleForceConvention::FibreForceOpenSim33;
  for (Eigen::Index j = 0; j < m.active.size(); ++j) {
    const muscle::RigidTendonState s = muscle::rigidTendonState(m.curves[static_cast<size_t>(j)], m.params[static_cast<size_t>(j)],
                                                                trial.paths.length(f, j), trial.paths.lengtheningSpeed(f, j));
    const double scale = noCos ? 1.0 / s.cosPennation : 1.0;
    const bool on = model.muscles()[static_cast<size_t>(j)].appliesForce;
    m.active[j] = on ? s.activeForcePerActivation * scale : 0.0;
    m.passive[j] = on ? s.passiveForce * scale : 0.0;
  }
}

/// The frame's equalities: A = [r·F | o], b = τ (less the passive moments when asked).
void setFrameConstraints(const mechanics::Trial& trial, int f, const MuscleForces& m, bool subtractPassive, Problem& p) {
  p.qp.b = trial.freeGeneralizedForce.row(f).transpose();
  for (int r = 0; r < p.rows; ++r) {
    const model::CoordinateId c = trial.freeCoordinates[static_cast<size_t>(r)];
    for (int j = 0; j < p.muscles; ++j) {
      const double arm = trial.momentArm(f, c, j);
      p.qp.A(r, j) = arm * m.active[j];
      if (subtractPassive) p.qp.b[r] -= arm * m.passive[j];
    }
  }
}

Table makeTable(const std::string& name, const std::vector<std::string>& labels, const std::vector<double>& time) {
  Table t;
  t.name = name;
  t.labels = labels;
  t.time = time;
  t.data.resize(static_cast<Eigen::Index>(time.size()), static_cast<Eigen::Index>(labels.size()));
  return t;
}

/// The result's tables, labelled with OpenSim's names, and the per-frame records.
StaticOptimizationResult makeResult(const model::Model& model, const mechanics::Trial& trial, const Problem& p) {
  StaticOptimizationResult out;
  std::vector<std::string> variables;
  for (const model::Muscle& mu : model.muscles()) variables.push_back(mu.name);
  for (int a : p.actuator) variables.push_back(model.actuators()[static_cast<size_t>(a)].name);
  out.activation = makeTable("Static Optimization", variables, trial.time);
  out.force = makeTable("Static Optimization", variables, trial.time);
  std::vector<std::string> rows;
  for (model::CoordinateId c : trial.freeCoordinates)
    rows.push_back(io::generalizedForceLabel(model.coordinate(c).name, model.coordinate(c).motionType));
  out.momentTarget = makeTable("Static Optimization moment target", rows, trial.time);
  out.muscleMoment = makeTable("Static Optimization muscle moments", rows, trial.time);
  out.coordinates = trial.freeCoordinates;
  out.frames.resize(trial.time.size());
  return out;
}

/// Writes frame f of `out` from the QP's solution.
void recordFrame(Problem& p, const QPResult& res, const MuscleForces& m, int f, double time,
                 StaticOptimizationResult& out) {
  StaticOptimizationFrame& fr = out.frames[static_cast<size_t>(f)];
  fr.time = time;
  fr.status = res.status;
  fr.iterations = res.iterations;
  fr.kktResidual = res.kktResidual;
  p.residual.noalias() = p.qp.A * res.x;
  p.residual -= p.qp.b;
  fr.maxMomentError = p.rows > 0 ? p.residual.cwiseAbs().maxCoeff() : 0.0;
  out.momentTarget.data.row(f) = p.qp.b.transpose();
  p.muscleMoment.noalias() = p.qp.A.leftCols(p.muscles) * res.x.head(p.muscles);
  out.muscleMoment.data.row(f) = p.muscleMoment.transpose();
  for (int j = 0; j < p.variables(); ++j) {
    out.activation.data(f, j) = res.x[j];
    out.force.data(f, j) = res.x[j] * (j < p.muscles ? m.active[j] : p.qp.A(p.actuatorRow[static_cast<size_t>(j - p.muscles)], j));
  }
  for (int j = p.muscles; j < p.variables(); ++j) {
    const double reserve = std::abs(out.force.data(f, j));
    if (reserve > fr.maxReserve || fr.maxReserveColumn < 0) {
      fr.maxReserve = reserve;
      fr.maxReserveColumn = j;
    }
  }
}

}  // namespace

StaticOptimizationResult solveStaticOptimization(const model::Model& model, const mechanics::Trial& trial,
                                                 const StaticOptimizationSettings& settings) {
  if (trial.freeGeneralizedForce.size() == 0 || trial.paths.length.size() == 0)
    throw std::logic_error("solveStaticOptimization: the trial needs inverse dynamics and muscle paths");
  const std::vector<double> weight = muscleWeights(model, settings.volumeWeighted);
  Problem p = buildProblem(model, trial, settings, weight);
  MuscleForces m = makeMuscleForces(model);
  StaticOptimizationResult out = makeResult(model, trial, p);
  out.muscleWeight = weight;
  QPSolver solver(p.variables(), p.rows);
  for (int f = 0; f < trial.frames(); ++f) {
    calcMuscleForces(model, trial, f, settings.convention, m);
    setFrameConstraints(trial, f, m, settings.subtractPassive, p);
    const QPResult& res = solver.solve(p.qp, settings.maxIterations, settings.warmStart ? QPStart::Warm : QPStart::Cold);
    recordFrame(p, res, m, f, trial.time[static_cast<size_t>(f)], out);
  }
  return out;
}

StaticOptimizationResult runStaticOptimizationTrial(const model::Model& model, const Table& coordinates,
                                                    const mechanics::ExternalLoadSet* loads,
                                                    const StaticOptimizationSettings& settings) {
  mechanics::TrialSettings ts = settings.trial;
  ts.inverseDynamics = ts.musclePaths = true;
  return solveStaticOptimization(model, mechanics::prepareTrial(model, coordinates, loads, nullptr, ts), settings);
}

std::vector<std::string> freeSecondaryKneeCoordinates(const model::Model& model) {
  std::vector<std::string> out;
  std::vector<std::string> kneesWithFlexion;
  for (const auto& c : model.coordinates()) {
    if (c.locked || c.dependent || c.prescribed) continue;
    std::string joint;
    for (char ch : c.joint) joint += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    if (joint.find("pf") != std::string::npos || joint.find("patell") != std::string::npos) {
      out.push_back(c.name);
    } else if (joint.find("knee") != std::string::npos) {
      if (std::find(kneesWithFlexion.begin(), kneesWithFlexion.end(), c.joint) == kneesWithFlexion.end()) kneesWithFlexion.push_back(c.joint);
      else out.push_back(c.name);
    }
  }
  return out;
}

}  // namespace myoknee::solve
