// Per-frame weighted least-squares inverse kinematics (projected Levenberg–Marquardt): the problem
// from a task set and the frame solve; the trial runner and its error tables are in
// inverse_kinematics_trial.cpp.
#include "myoknee/mechanics/inverse_kinematics.h"

#include "myoknee/units.h"

#include "myoknee/error.h"
#include "myoknee/io/degrees_rule.h"
#include "myoknee/mechanics/kinematics.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace myoknee::mechanics {
namespace {


bool isRotational(const model::Coordinate& c) { return c.motionType == model::MotionType::Rotational; }

/// Linear interpolation of column `col` of `t` at `time` (clamped at the ends; no allocation).
double interpolate(const Table& t, int col, double time) {
  const auto& ts = t.time;
  if (time <= ts.front()) return t.data(0, col);
  if (time >= ts.back()) return t.data(t.rows() - 1, col);
  const auto it = std::upper_bound(ts.begin(), ts.end(), time);
  const Eigen::Index i1 = it - ts.begin(), i0 = i1 - 1;
  const double a = (time - ts[i0]) / (ts[i1] - ts[i0]);
  return (1 - a) * t.data(i0, col) + a * t.data(i1, col);
}


/// q from the free variables z: locked coordinates keep their value, dependents follow.
void setCoordinates(const Model& model, Data& data, const IKWorkspace& ws, const Eigen::VectorXd& z) {
  for (size_t k = 0; k < ws.free.size(); ++k) data.q[ws.free[k]] = z[static_cast<Eigen::Index>(k)];
  applyCouplers(model, data.q);
  calcPositionKinematics(model, data);
  calcMarkerPositions(model, data);
}

/// Weighted residual at the realized state: markers (zero rows where absent), then coordinate tasks.
void calcResidual(const Model& model, const Data& data, const IKProblem& problem, const IKWorkspace& ws,
                  const MarkerTable& markers, Eigen::Index frame, Eigen::VectorXd& r) {
  for (size_t i = 0; i < problem.markers.size(); ++i) {
    const auto& t = problem.markers[i];
    const Eigen::Index row = 3 * static_cast<Eigen::Index>(i);
    if (!ws.present[i]) { r.segment<3>(row).setZero(); continue; }
    const SimTK::Vec3& x = data.markers_G[t.marker.value];
    const double s = std::sqrt(t.weight);
    for (int a = 0; a < 3; ++a) r[row + a] = s * (x[a] - markers.xyz(frame, 3 * t.column + a));
  }
  const Eigen::Index base = 3 * static_cast<Eigen::Index>(problem.markers.size());
  for (size_t j = 0; j < problem.coordinates.size(); ++j) {
    const auto& c = problem.coordinates[j];
    r[base + static_cast<Eigen::Index>(j)] = std::sqrt(c.weight) * (data.q[c.coordinate.value] - ws.coordinateGoal[static_cast<Eigen::Index>(j)]);
  }
}

/// ∂q/∂z at data.q: identity on the free coordinates, the coupler chain rule on dependents.
void calcCoordinateJacobian(const Model& model, const Data& data, IKWorkspace& ws) {
  for (const auto& c : model.couplers()) ws.dq_dz.row(c.dependent.value).setZero();
  for (const auto& c : model.couplers()) {
    const double slope = c.scale * c.function->calc(data.q[c.independent.value], 1);
    ws.dq_dz.row(c.dependent.value) = slope * ws.dq_dz.row(c.independent.value);
  }
}

/// Weighted residual Jacobian ∂r/∂z at the realized state.
void calcResidualJacobian(const Model& model, Data& data, const IKProblem& problem, IKWorkspace& ws) {
  calcMarkerJacobian(model, data);
  calcCoordinateJacobian(model, data, ws);
  for (size_t i = 0; i < problem.markers.size(); ++i) {
    const Eigen::Index row = 3 * static_cast<Eigen::Index>(i);
    if (!ws.present[i]) { ws.jacobian.middleRows<3>(row).setZero(); continue; }
    const double s = std::sqrt(problem.markers[i].weight);
    ws.jacobian.middleRows<3>(row).noalias() = s * data.markerJacobian.middleRows<3>(3 * problem.markers[i].marker.value) * ws.dq_dz;
  }
  const Eigen::Index base = 3 * static_cast<Eigen::Index>(problem.markers.size());
  for (size_t j = 0; j < problem.coordinates.size(); ++j) {
    const auto& c = problem.coordinates[j];
    ws.jacobian.row(base + static_cast<Eigen::Index>(j)) = std::sqrt(c.weight) * ws.dq_dz.row(c.coordinate.value);
  }
}

}  // namespace

bool markerPresent(const MarkerTable& markers, Eigen::Index frame, int column) {
  const auto p = markers.xyz.block<1, 3>(frame, 3 * column);
  return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
}

IKProblem makeIKProblem(const Model& model, const MarkerTable& markers, const IKTaskSet* tasks,
                        const Table* coordinateFile) {
  IKProblem p;
  if (tasks) {
    for (const auto& t : tasks->markers) {
      if (!t.apply) continue;
      const auto id = model.findMarker(t.name);
      const int col = markers.marker(t.name);
      if (!id || col < 0) continue;
      p.reportedMarkers.push_back({*id, col, t.weight});
      if (t.weight > 0) p.markers.push_back({*id, col, t.weight});
    }
  } else {
    for (int m = 0; m < model.numMarkers(); ++m) {
      const int col = markers.marker(model.markers()[m].name);
      if (col >= 0) p.markers.push_back({model::MarkerId{m}, col, 1.0});
    }
    p.reportedMarkers = p.markers;
  }
  if (p.markers.empty())
    throw InputError(inputMessage(markers.source, "",
        fmt::format("no marker with a positive weight is both in model '{}' and in the marker file{}", model.name(),
                    tasks ? " among the applied IK marker tasks" : "")));

  if (tasks) {
    bool fromFile = false;
    for (const auto& t : tasks->coordinates) fromFile |= t.apply && t.weight > 0 && t.valueType == IKCoordinateTask::ValueType::FromFile;
    if (fromFile) {
      if (!coordinateFile) throw InputError(inputMessage(markers.source, "", "a from_file coordinate task needs a coordinate file"));
      p.coordinateReference = *coordinateFile;
      const io::DegreesRule rule = io::degreesRule(*coordinateFile);
      for (Eigen::Index c = 0; c < static_cast<Eigen::Index>(p.coordinateReference.labels.size()); ++c) {
        const auto id = model.findCoordinate(p.coordinateReference.labels[c]);
        if (id && coordinateFile->inDegrees &&
            io::inDegreesUnder(rule, model.coordinate(*id).motionType, model.coordinate(*id).opensim4MotionType))
          p.coordinateReference.data.col(c) *= kDegToRad;
      }
      p.coordinateReference.inDegrees = false;
    }
    for (const auto& t : tasks->coordinates) {
      if (!t.apply || t.weight <= 0) continue;
      if (!model.findCoordinate(t.name))
        throw InputError(inputMessage(t.source, t.where, fmt::format("IK coordinate task: coordinate '{}' does not exist in model '{}'",
                                                                     t.name, model.name())));
      const model::CoordinateId id = *model.findCoordinate(t.name);
      IKCoordinateTarget c{id, t.weight, model.coordinate(id).defaultValue, -1};
      if (t.valueType == IKCoordinateTask::ValueType::ManualValue)
        c.value = isRotational(model.coordinate(id)) ? t.value * kDegToRad : t.value;
      else if (t.valueType == IKCoordinateTask::ValueType::FromFile)
        c.column = p.coordinateReference.requireColumn(t.name);
      p.coordinates.push_back(c);
    }
  }
  // Too few markers to determine the coordinates: fewer equations (3 per marker, 1 per
  // coordinate task) than free coordinates is an error, naming the counts.
  int free = 0;
  for (const auto& c : model.coordinates()) free += (!c.locked && !c.prescribed && !c.dependent) ? 1 : 0;
  const size_t equations = 3 * p.markers.size() + p.coordinates.size();
  if (equations < static_cast<size_t>(free))
    throw InputError(inputMessage(markers.source, "",
        fmt::format("{} tracked marker{} ({} of the marker file's {}) and {} coordinate task{} give {} equations for the {} free "
                    "coordinates of model '{}': too few markers to determine the coordinates",
                    p.markers.size(), p.markers.size() == 1 ? "" : "s", p.markers.size(), markers.markers.size(), p.coordinates.size(),
                    p.coordinates.size() == 1 ? "" : "s", equations, free, model.name())));
  return p;
}

IKWorkspace::IKWorkspace(const Model& model, const IKProblem& problem) {
  const int nc = model.numCoordinates();
  for (int i = 0; i < nc; ++i) {
    const auto& c = model.coordinates()[i];
    if (!c.locked && !c.prescribed && !c.dependent) free.push_back(i);
  }
  const Eigen::Index nf = static_cast<Eigen::Index>(free.size());
  const Eigen::Index nr = 3 * static_cast<Eigen::Index>(problem.markers.size()) + static_cast<Eigen::Index>(problem.coordinates.size());
  dq_dz = Eigen::MatrixXd::Zero(nc, nf);
  zLower.resize(nf);
  zUpper.resize(nf);
  for (Eigen::Index k = 0; k < nf; ++k) {
    const auto& c = model.coordinates()[free[k]];
    dq_dz(free[k], k) = 1.0;
    zLower[k] = c.clamped ? c.rangeMin : -std::numeric_limits<double>::infinity();
    zUpper[k] = c.clamped ? c.rangeMax : std::numeric_limits<double>::infinity();
  }
  z.resize(nf);
  zTrial.resize(nf);
  step.resize(nf);
  gradient.resize(nf);
  residual.resize(nr);
  residualTrial.resize(nr);
  coordinateGoal.resize(static_cast<Eigen::Index>(problem.coordinates.size()));
  jacobian.resize(nr, nf);
  hessian.resize(nf, nf);
  secondOrder = Eigen::MatrixXd::Zero(nf, nf);
  jacobianPrev.resize(nr, nf);
  secantS.resize(nf);
  secantY.resize(nf);
  secantSS.resize(nf);
  system.resize(nf, nf);
  ldlt = Eigen::LDLT<Eigen::MatrixXd>(nf);
  qTrial.resize(nc);
  present.assign(problem.markers.size(), 0);
  atBound.assign(free.size(), 0);
}

FrameStatus solveIKFrame(const Model& model, Data& data, const IKProblem& problem, IKWorkspace& ws,
                         const MarkerTable& markers, Eigen::Index frame) {
  FrameStatus st;
  const Eigen::Index nf = static_cast<Eigen::Index>(ws.free.size());
  for (int i = 0; i < model.numCoordinates(); ++i) {
    const auto& c = model.coordinates()[i];
    if (c.locked || c.prescribed) data.q[i] = c.defaultValue;
  }
  for (size_t i = 0; i < problem.markers.size(); ++i) ws.present[i] = markerPresent(markers, frame, problem.markers[i].column);
  for (size_t j = 0; j < problem.coordinates.size(); ++j) {
    const auto& c = problem.coordinates[j];
    ws.coordinateGoal[static_cast<Eigen::Index>(j)] =
        c.column >= 0 ? interpolate(problem.coordinateReference, c.column, markers.time[frame]) : c.value;
  }
  for (Eigen::Index k = 0; k < nf; ++k) ws.z[k] = std::clamp(data.q[ws.free[k]], ws.zLower[k], ws.zUpper[k]);

  setCoordinates(model, data, ws, ws.z);
  calcResidual(model, data, problem, ws, markers, frame, ws.residual);
  double cost = ws.residual.squaredNorm();
  double lambda = 1e-3;
  ws.secondOrder.setZero();
  const int maxIterations = problem.maxIterations;
  while (st.iterations < maxIterations) {
    ++st.iterations;
    calcResidualJacobian(model, data, problem, ws);
    ws.gradient.noalias() = ws.jacobian.transpose() * ws.residual;
    // Second-order term Σ r_k ∇²r_k of the cost Hessian, learned by secant updates from the
    // change of the Jacobian along accepted steps (sized as in NL2SOL, PSB update): it restores
    // fast convergence where residuals are large and the model is weakly observed (forearm
    // pronation from two markers), where plain Gauss–Newton converges only linearly.
    if (st.iterations > 1) {
      ws.secantY.noalias() = (ws.jacobian - ws.jacobianPrev).transpose() * ws.residual;
      const double ss = ws.secantS.squaredNorm();
      ws.secantSS.noalias() = ws.secondOrder * ws.secantS;
      const double sSs = ws.secantS.dot(ws.secantSS);
      const double sy = ws.secantS.dot(ws.secantY);
      if (sSs > 0) ws.secondOrder *= std::min(1.0, std::abs(sy) / sSs);
      ws.secantSS.noalias() = ws.secondOrder * ws.secantS;
      ws.secantY -= ws.secantSS;  // y − S s
      if (ss > 0) {
        const double ys = ws.secantY.dot(ws.secantS);
        ws.secondOrder.noalias() += (ws.secantY * ws.secantS.transpose() + ws.secantS * ws.secantY.transpose()) / ss;
        ws.secondOrder.noalias() -= (ys / (ss * ss)) * ws.secantS * ws.secantS.transpose();
      }
    }
    ws.jacobianPrev = ws.jacobian;
    ws.hessian.noalias() = ws.jacobian.transpose() * ws.jacobian;
    ws.hessian += ws.secondOrder;
    // Variables on a bound that the descent direction pushes outward are held there.
    for (Eigen::Index k = 0; k < nf; ++k)
      ws.atBound[k] = (ws.z[k] <= ws.zLower[k] && ws.gradient[k] > 0) || (ws.z[k] >= ws.zUpper[k] && ws.gradient[k] < 0);
    double gradNorm = 0, diagMax = 0;
    for (Eigen::Index k = 0; k < nf; ++k) {
      if (!ws.atBound[k]) gradNorm = std::max(gradNorm, std::abs(ws.gradient[k]));
      diagMax = std::max(diagMax, ws.hessian(k, k));
    }
    if (gradNorm <= 1e-30) { st.converged = true; break; }

    bool accepted = false;
    double costTrial = cost;
    while (lambda < 1e12) {
      // Active set: a variable on a bound whose step points outward is held there and the
      // step re-solved without it, until no held-out variable remains.
      for (Eigen::Index pass = 0; pass <= nf; ++pass) {
        ws.system = ws.hessian;
        for (Eigen::Index k = 0; k < nf; ++k) ws.system(k, k) += lambda * std::max(ws.hessian(k, k), 1e-9 * diagMax + 1e-30);
        ws.step = -ws.gradient;
        for (Eigen::Index k = 0; k < nf; ++k) {
          if (!ws.atBound[k]) continue;
          ws.system.row(k).setZero();
          ws.system.col(k).setZero();
          ws.system(k, k) = 1.0;
          ws.step[k] = 0;
        }
        ws.ldlt.compute(ws.system);
        ws.ldlt.solveInPlace(ws.step);
        bool changed = false;
        for (Eigen::Index k = 0; k < nf; ++k) {
          if (ws.atBound[k]) continue;
          if ((ws.z[k] <= ws.zLower[k] && ws.step[k] < 0) || (ws.z[k] >= ws.zUpper[k] && ws.step[k] > 0)) {
            ws.atBound[k] = 1;
            changed = true;
          }
        }
        if (!changed) break;
      }
      for (Eigen::Index k = 0; k < nf; ++k) ws.zTrial[k] = std::clamp(ws.z[k] + ws.step[k], ws.zLower[k], ws.zUpper[k]);
      setCoordinates(model, data, ws, ws.zTrial);
      calcResidual(model, data, problem, ws, markers, frame, ws.residualTrial);
      costTrial = ws.residualTrial.squaredNorm();
      if (costTrial <= cost) { accepted = true; break; }
      lambda *= 10;
    }
    if (!accepted) {
      // No decrease even with tiny steps: the minimum is reached to rounding when the
      // gradient is negligible against the cost curvature; otherwise report failure.
      setCoordinates(model, data, ws, ws.z);
      st.converged = gradNorm <= 1e-12 * std::max(1.0, diagMax);
      break;
    }
    const double stepMax = (ws.zTrial - ws.z).lpNorm<Eigen::Infinity>();
    const double decrease = cost - costTrial;
    ws.secantS = ws.zTrial - ws.z;
    ws.z.swap(ws.zTrial);
    ws.residual.swap(ws.residualTrial);
    cost = costTrial;
    lambda = std::max(lambda * 0.1, 1e-9);
    if (stepMax <= problem.tolerance || decrease <= 1e-15 * cost) { st.converged = true; break; }
  }
  st.cost = cost;
  return st;
}

MarkerErrors calcMarkerErrors(const Model& model, const Data& data, const IKProblem& problem,
                              const MarkerTable& markers, Eigen::Index frame) {
  MarkerErrors e;
  double maxSq = 0;
  for (const auto& t : problem.reportedMarkers) {
    if (!markerPresent(markers, frame, t.column)) continue;
    const SimTK::Vec3& x = data.markers_G[t.marker.value];
    double sq = 0;
    for (int a = 0; a < 3; ++a) sq += (x[a] - markers.xyz(frame, 3 * t.column + a)) * (x[a] - markers.xyz(frame, 3 * t.column + a));
    e.totalSquared += sq;
    maxSq = std::max(maxSq, sq);
    ++e.count;
  }
  e.rms = e.count ? std::sqrt(e.totalSquared / e.count) : 0.0;
  e.max = std::sqrt(maxSq);
  return e;
}

double calcIKCost(const Model& model, Data& data, const IKProblem& problem, const MarkerTable& markers, Eigen::Index frame) {
  calcPositionKinematics(model, data);
  calcMarkerPositions(model, data);
  double cost = 0;
  for (const auto& t : problem.markers) {
    if (!markerPresent(markers, frame, t.column)) continue;
    const SimTK::Vec3& x = data.markers_G[t.marker.value];
    for (int a = 0; a < 3; ++a) cost += t.weight * std::pow(x[a] - markers.xyz(frame, 3 * t.column + a), 2);
  }
  for (const auto& c : problem.coordinates) {
    const double goal = c.column >= 0 ? interpolate(problem.coordinateReference, c.column, markers.time[frame]) : c.value;
    cost += c.weight * std::pow(data.q[c.coordinate.value] - goal, 2);
  }
  return cost;
}

}  // namespace myoknee::mechanics
