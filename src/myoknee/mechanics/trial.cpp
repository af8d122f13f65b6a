#include "myoknee/mechanics/trial.h"

#include "myoknee/error.h"
#include "myoknee/io/opensim_labels.h"
#include "myoknee/mechanics/kinematics.h"
#include "myoknee/muscle/activation.h"
#include "myoknee/signal/opensim_filter.h"

#include <Eigen/QR>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace myoknee::mechanics {

void requireSplineRows(const Table& coordinates) {
  if (coordinates.time.size() < kMinSplineRows)
    throw InputError(inputMessage(coordinates.source, "",
        fmt::format("{} data row{}; the quintic GCV splines of the coordinates (OpenSim's) need at least {}",
                    coordinates.time.size(), coordinates.time.size() == 1 ? "" : "s", kMinSplineRows)));
}

namespace {

/// The frames: the explicit times (checked against the coordinates), else OpenSim's rows.
std::vector<double> frameTimes(const Table& coordinates, const TrialSettings& s) {
  requireSplineRows(coordinates);
  const double t0 = coordinates.time.front(), t1 = coordinates.time.back();
  if (!s.times.empty()) {
    // Within the coordinates, or a round-off outside as OpenSim's resampled rows are (where the
    // splines extrapolate): half a sample.
    const double tol = coordinates.time.size() > 1 ? 0.5 * (coordinates.time[1] - coordinates.time[0]) : 1e-6;
    if (s.times.front() < t0 - tol || s.times.back() > t1 + tol)
      throw InputError(inputMessage(coordinates.source, "",
          fmt::format("times within the coordinates' {}–{} s; {}–{} s were asked", t0, t1, s.times.front(), s.times.back())));
    return s.times;
  }
  std::vector<double> at = signal::outputTimesLikeOpenSim(coordinates.time, s.lowpassCutoff, s.startTime, s.endTime);
  if (at.empty())
    throw InputError(inputMessage(coordinates.source, "",
        fmt::format("time range {}–{} s holds no sample of the coordinates ({}–{} s)", s.startTime, s.endTime, t0, t1)));
  return at;
}

/// OpenSim's resampled rows may lie a round-off outside the data, where the loads' splines
/// extrapolate: half a coordinate sample is accepted, more is an error.
void checkLoadsCover(const Table& coordinates, const ExternalLoadSet& loads, const std::vector<double>& at) {
  const double slack = coordinates.time.size() > 1 ? 0.5 * (coordinates.time[1] - coordinates.time[0]) : 1e-9;
  if (at.front() < loads.startTime() - slack || at.back() > loads.endTime() + slack)
    throw InputError(inputMessage(loads.file(), "",
        fmt::format("external loads cover {}–{} s, but the trial needs {}–{} s", loads.startTime(), loads.endTime(),
                    at.front(), at.back())));
}

/// τ per coordinate at every frame (data.q, q̇, q̈ from the trial).
void calcTrialInverseDynamics(const model::Model& model, const TrialSettings& s, Trial& t) {
  t.generalizedForce.resize(t.frames(), model.numCoordinates());
  model::Data data(model);
  std::vector<BodyLoad> bodyLoads;
  bodyLoads.reserve(t.loads ? t.loads->size() : 0);
  for (int f = 0; f < t.frames(); ++f) {
    data.q = t.q.row(f).transpose();
    data.qdot = t.qdot.row(f).transpose();
    data.qddot = t.qddot.row(f).transpose();
    bodyLoads.clear();
    if (t.loads) {
      calcPositionKinematics(model, data);
      t.loads->calcLoads(model, data, t.time[static_cast<size_t>(f)], bodyLoads);
    }
    calcInverseDynamics(model, data, bodyLoads, s.forces);
    t.generalizedForce.row(f) = data.tau.transpose();
  }
}

/// The free coordinates and τ folded onto them: τ_i + Σ_d τ_d ∂q_d/∂q_i over the couplers.
void foldOntoFreeCoordinates(const model::Model& model, Trial& t) {
  const auto& coords = model.coordinates();
  t.freeRow.assign(coords.size(), -1);
  for (size_t c = 0; c < coords.size(); ++c) {
    if (coords[c].locked || coords[c].dependent) continue;
    t.freeRow[c] = static_cast<int>(t.freeCoordinates.size());
    t.freeCoordinates.push_back(model::CoordinateId{static_cast<int>(c)});
  }
  if (t.generalizedForce.size() == 0) return;
  t.freeGeneralizedForce.resize(t.frames(), static_cast<Eigen::Index>(t.freeCoordinates.size()));
  for (size_t r = 0; r < t.freeCoordinates.size(); ++r)
    t.freeGeneralizedForce.col(static_cast<Eigen::Index>(r)) = t.generalizedForce.col(t.freeCoordinates[r].value);
  for (const model::Coupler& cp : model.couplers()) {
    const int r = t.freeRow[static_cast<size_t>(cp.independent.value)];
    if (r < 0) continue;
    for (int f = 0; f < t.frames(); ++f)
      t.freeGeneralizedForce(f, r) +=
          t.generalizedForce(f, cp.dependent.value) * cp.scale * cp.function->calc(t.q(f, cp.independent.value), 1);
  }
}

}  // namespace

void setTrialEmg(const model::Model& model, const Table& ex, double delay, Trial& t) {
  std::unordered_map<std::string, int> muscleIndex;
  for (size_t j = 0; j < model.muscles().size(); ++j) muscleIndex[model.muscles()[j].name] = static_cast<int>(j);
  const Eigen::Index nm = static_cast<Eigen::Index>(model.muscles().size());
  t.hasEmg.assign(model.muscles().size(), 0);
  t.emg = Eigen::MatrixXd::Constant(t.frames(), nm, std::nan(""));
  t.electromechanicalDelay = delay;
  // The EMG must cover the frames shifted by the delay; before its first sample (at most d before
  // the first frame, as when EMG and kinematics start together) the first value is held.
  const double first = t.time.front() - delay, last = t.time.back() - delay;
  if (ex.rows() < 2 || t.time.front() < ex.time.front() - 1e-6 || last > ex.time.back() + 1e-6)
    throw InputError(inputMessage(ex.source, "time",
        fmt::format("EMG covering the frames shifted by the electromechanical delay, {}–{} s", first, last)));
  if (first < ex.time.front() - 1e-6)
    t.warnings.push_back(fmt::format("EMG starts {} s after the first frame's delayed time: its first sample is held there",
                                     ex.time.front() - first));
  for (size_t c = 0; c < ex.labels.size(); ++c) {
    const auto it = muscleIndex.find(ex.labels[c]);
    if (it == muscleIndex.end())
      throw InputError(inputMessage(ex.source, "column " + ex.labels[c], "the name of a muscle of model " + model.name()));
    const Eigen::Index col = static_cast<Eigen::Index>(c);
    for (Eigen::Index r = 0; r < ex.rows(); ++r) {
      const double v = ex.data(r, col);
      if (!(v >= -1e-9 && v <= 1 + 1e-9))
        throw InputError(inputMessage(ex.source, fmt::format("column {} at t = {}", ex.labels[c], ex.time[static_cast<size_t>(r)]),
                                      fmt::format("a normalised excitation in [0, 1] (got {})", v)));
    }
    const int j = it->second;
    t.hasEmg[static_cast<size_t>(j)] = 1;
    const Eigen::VectorXd v = ex.data.col(col);
    for (int f = 0; f < t.frames(); ++f)
      t.emg(f, j) = muscle::delayedExcitation(ex.time.data(), v.data(), ex.rows(), t.time[static_cast<size_t>(f)], delay);
  }
}

double Trial::momentArm(int frame, model::CoordinateId c, int muscle) const {
  const int col = paths.coordinateColumn.empty() ? -1 : paths.coordinateColumn[static_cast<size_t>(c.value)];
  return col < 0 ? 0.0 : paths.momentArm[static_cast<size_t>(col)](frame, muscle);
}

SecondaryFold fitSecondaryFold(const model::Model& model, const Trial& trial, const std::vector<std::string>& secondary,
                               const std::string& driver, const std::string& where) {
  SecondaryFold fold;
  const auto d = model.findCoordinate(driver);
  if (!d) throw InputError(inputMessage(where, "secondary driver " + driver, "a coordinate of model " + model.name()));
  fold.driver = *d;
  const Eigen::Index frames = trial.frames();
  const Eigen::VectorXd q = trial.q.col(d->value);
  Eigen::MatrixXd V(frames, 4);
  V.col(0).setOnes();
  V.col(1) = q;
  V.col(2) = q.array().square();
  V.col(3) = q.array().cube();
  const auto qr = V.colPivHouseholderQr();
  fold.slope.resize(frames, static_cast<Eigen::Index>(secondary.size()));
  for (size_t k = 0; k < secondary.size(); ++k) {
    const auto sc = model.findCoordinate(secondary[k]);
    if (!sc) throw InputError(inputMessage(where, "secondary coordinate " + secondary[k], "a coordinate of model " + model.name()));
    if (*sc == *d) throw InputError(inputMessage(where, "secondary coordinate " + secondary[k], "a coordinate other than the driver"));
    fold.secondary.push_back(*sc);
    const Eigen::VectorXd qs = trial.q.col(sc->value);
    const Eigen::VectorXd c = qr.solve(qs);
    fold.fitRms.push_back(std::sqrt((V * c - qs).squaredNorm() / static_cast<double>(frames)));
    fold.slope.col(static_cast<Eigen::Index>(k)) = (c[1] + 2 * c[2] * q.array() + 3 * c[3] * q.array().square()).matrix();
  }
  return fold;
}

Eigen::VectorXd foldedGeneralizedForce(const Trial& trial, const SecondaryFold& fold) {
  Eigen::VectorXd tau = trial.freeGeneralizedForce.col(trial.freeRow[static_cast<size_t>(fold.driver.value)]);
  for (size_t k = 0; k < fold.secondary.size(); ++k)
    tau += fold.slope.col(static_cast<Eigen::Index>(k)).cwiseProduct(trial.generalizedForce.col(fold.secondary[k].value));
  return tau;
}

Eigen::MatrixXd foldedMomentArm(const Trial& trial, const SecondaryFold& fold) {
  const Eigen::Index nm = trial.paths.length.cols();
  auto arm = [&](model::CoordinateId c) -> Eigen::MatrixXd {
    const int col = trial.paths.coordinateColumn[static_cast<size_t>(c.value)];
    return col < 0 ? Eigen::MatrixXd::Zero(trial.frames(), nm) : trial.paths.momentArm[static_cast<size_t>(col)];
  };
  Eigen::MatrixXd r = arm(fold.driver);
  for (size_t k = 0; k < fold.secondary.size(); ++k) r += fold.slope.col(static_cast<Eigen::Index>(k)).asDiagonal() * arm(fold.secondary[k]);
  return r;
}

Trial prepareTrial(const model::Model& model, const Table& coordinates, const ExternalLoadSet* loads,
                   const Table* excitations, const TrialSettings& settings) {
  Trial t;
  t.loads = loads;
  // Coordinates by name, once; then the frames and OpenSim's kinematics at them.
  const Eigen::MatrixXd Q = coordinatesFromTable(model, coordinates);
  signal::requireLowpassCutoff(settings.lowpassCutoff, coordinates.time, coordinates.source);
  t.time = frameTimes(coordinates, settings);
  if (loads && settings.inverseDynamics) checkLoadsCover(coordinates, *loads, t.time);
  const signal::SplinedKinematics k = signal::splineKinematicsLikeOpenSim(coordinates.time, Q, settings.lowpassCutoff, t.time);
  t.q = k.q;
  t.qdot = k.qdot;
  t.qddot = k.qddot;

  if (settings.inverseDynamics) calcTrialInverseDynamics(model, settings, t);
  foldOntoFreeCoordinates(model, t);
  if (settings.musclePaths) {
    model::Data data(model);
    t.paths = muscle::calcMusclePathTrial(model, data, t.q, t.qdot, true);
  }
  if (excitations) setTrialEmg(model, *excitations, settings.electromechanicalDelay, t);
  return t;
}

Table inverseDynamicsTable(const model::Model& model, const Trial& trial) {
  Table out;
  out.name = "Inverse Dynamics Generalized Forces";
  out.inDegrees = false;
  for (const auto& c : model.coordinates()) out.labels.push_back(io::generalizedForceLabel(c.name, c.motionType));
  out.time = trial.time;
  out.data = trial.generalizedForce;
  return out;
}

}  // namespace myoknee::mechanics
