// Inverse kinematics over a trial: the frame range, the per-frame solves warm-started from the
// previous frame, and OpenSim's marker-error table (declared in inverse_kinematics.h).
#include "myoknee/mechanics/inverse_kinematics.h"

#include "myoknee/error.h"
#include "myoknee/io/degrees_rule.h"
#include "myoknee/mechanics/kinematics.h"
#include "myoknee/units.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace myoknee::mechanics {

std::pair<Eigen::Index, Eigen::Index> frameRange(const MarkerTable& markers, double start, double end) {
  const auto& t = markers.time;
  if (t.empty()) throw InputError(inputMessage(markers.source, "", "the marker file has no frames"));
  const double half = t.size() > 1 ? 0.5 * (t.back() - t.front()) / static_cast<double>(t.size() - 1) : 0.0;
  if (!(start <= end) || start < t.front() - half - 1e-9 || end > t.back() + half + 1e-9)
    throw InputError(inputMessage(markers.source, "",
        fmt::format("time range {}–{} s is not within the marker data ({}–{} s)", start, end, t.front(), t.back())));
  auto nearest = [&](double time) {
    const auto it = std::lower_bound(t.begin(), t.end(), time);
    if (it == t.begin()) return Eigen::Index(0);
    if (it == t.end()) return static_cast<Eigen::Index>(t.size() - 1);
    const Eigen::Index i = it - t.begin();
    return (t[i] - time < time - t[i - 1]) ? i : i - 1;
  };
  return {nearest(start), nearest(end)};
}

namespace {

Table makeErrorTable() {
  Table e;
  e.name = "Model Marker Errors from IK";
  e.labels = {"total_squared_error", "marker_error_RMS", "marker_error_max", "markers_present"};
  e.inDegrees = false;
  e.comments.push_back(kNoMarkersNote);
  return e;
}

/// How many of the problem's tracked markers `frame` holds.
int markersPresent(const MarkerTable& markers, Eigen::Index frame, const IKProblem& problem) {
  int n = 0;
  for (const auto& m : problem.markers) n += markerPresent(markers, frame, m.column) ? 1 : 0;
  return n;
}

}  // namespace

IKResult runInverseKinematics(const Model& model, const MarkerTable& markers, const IKProblem& problem,
                              double start, double end) {
  const auto [first, last] = frameRange(markers, start, end);
  const Eigen::Index n = last - first + 1;
  const int nc = model.numCoordinates();
  IKResult res;
  res.coordinates.name = "Coordinates";
  res.coordinates.inDegrees = true;
  res.coordinates.comments = {"Units are S.I. units (second, meters, Newtons, ...)"};
  io::markOpenSim4DegreesRule(res.coordinates);
  for (const auto& c : model.coordinates()) res.coordinates.labels.push_back(c.name);
  res.coordinates.data.resize(n, nc);
  res.markerErrors = makeErrorTable();
  res.markerErrors.data.resize(n, 4);
  res.status.resize(static_cast<size_t>(n));

  // OpenSim 4's rule: a Coupled coordinate (GC5's knee_angle_r_beta) is written unconverted.
  std::vector<bool> inDegrees;
  for (const auto& c : model.coordinates()) inDegrees.push_back(io::inDegreesUnder(io::DegreesRule::OpenSim4, c.motionType, c.opensim4MotionType));
  Data data(model);
  IKWorkspace ws(model, problem);
  IKProblem firstProblem = problem;
  firstProblem.maxIterations = std::max(problem.maxIterations, 2000);  // the first frame starts from the default pose
  for (Eigen::Index f = first; f <= last; ++f) {
    const Eigen::Index row = f - first;
    res.status[row] = solveIKFrame(model, data, f == first ? firstProblem : problem, ws, markers, f);
    const MarkerErrors e = calcMarkerErrors(model, data, problem, markers, f);
    res.coordinates.time.push_back(markers.time[f]);
    res.markerErrors.time.push_back(markers.time[f]);
    for (int i = 0; i < nc; ++i)
      res.coordinates.data(row, i) = data.q[i] / (inDegrees[static_cast<size_t>(i)] ? kDegToRad : 1.0);
    const int present = markersPresent(markers, f, problem);
    res.markerErrors.data.row(row) << e.totalSquared, e.rms, e.max, present;
    if (present == 0) {  // nothing measured: errors undefined, written 0 with markers_present 0 (kNoMarkersNote)
      res.status[row].noMarkers = true;
      res.status[row].converged = false;
      res.markerErrors.data.row(row).head<3>().setZero();
    }
  }
  return res;
}

double meanMarkerRms(const Table& errors) {
  const Eigen::Index rms = errors.column("marker_error_RMS"), present = errors.column("markers_present");
  double sum = 0;
  int n = 0;
  for (Eigen::Index r = 0; rms >= 0 && r < errors.rows(); ++r)
    if (present < 0 || errors.data(r, present) > 0) sum += errors.data(r, rms), ++n;
  return n > 0 ? sum / n : 0.0;
}

Table calcMarkerErrorTable(const Model& model, const MarkerTable& markers, const IKProblem& problem,
                           const Table& coordinates) {
  Table e = makeErrorTable();
  e.data.resize(coordinates.rows(), 4);
  Data data(model);
  const Eigen::MatrixXd Q = coordinatesFromTable(model, coordinates);
  const auto& t = markers.time;
  const double half = t.size() > 1 ? 0.5 * (t.back() - t.front()) / static_cast<double>(t.size() - 1) : 1e-9;
  for (Eigen::Index r = 0; r < coordinates.rows(); ++r) {
    const double time = coordinates.time[r];
    const auto it = std::lower_bound(t.begin(), t.end(), time - half);
    if (it == t.end() || std::abs(*it - time) > half)
      throw InputError(inputMessage(coordinates.source, "", fmt::format("time {} s has no frame in marker file {}", time, markers.source)));
    const Eigen::Index f = it - t.begin();
    data.q = Q.row(r).transpose();
    calcPositionKinematics(model, data);
    calcMarkerPositions(model, data);
    const MarkerErrors m = calcMarkerErrors(model, data, problem, markers, f);
    e.time.push_back(time);
    const int present = markersPresent(markers, f, problem);
    e.data.row(r) << m.totalSquared, m.rms, m.max, present;
    if (present == 0) e.data.row(r).head<3>().setZero();
  }
  return e;
}

}  // namespace myoknee::mechanics
