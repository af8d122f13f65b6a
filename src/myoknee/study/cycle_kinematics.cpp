#include "myoknee/study/cycle_kinematics.h"

#include "myoknee/error.h"
#include "myoknee/mechanics/frame_pose.h"
#include "myoknee/mechanics/kinematics.h"
#include "myoknee/units.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace myoknee::study {

namespace {

constexpr double kTimeSlack = 1e-9;

/// Row `row` of `out` = `values` interpolated linearly at `t` (time strictly increasing, t within it).
void interpolateRow(const std::vector<double>& time, const Eigen::MatrixXd& values, double t, Eigen::MatrixXd& out, Eigen::Index row) {
  auto it = std::upper_bound(time.begin(), time.end(), t);
  size_t hi = static_cast<size_t>(std::distance(time.begin(), it));
  hi = std::clamp<size_t>(hi, 1, time.size() - 1);
  const size_t lo = hi - 1;
  const double w = std::clamp((t - time[lo]) / (time[hi] - time[lo]), 0.0, 1.0);
  out.row(row) = (1 - w) * values.row(static_cast<Eigen::Index>(lo)) + w * values.row(static_cast<Eigen::Index>(hi));
}

/// Rows of `values` sampled at 0, 1, …, 100 % of [start, end].
Eigen::MatrixXd sampleCycle(const std::vector<double>& time, const Eigen::MatrixXd& values, double start, double end) {
  Eigen::MatrixXd c(kCyclePoints, values.cols());
  for (int p = 0; p < kCyclePoints; ++p) interpolateRow(time, values, start + (end - start) * p / (kCyclePoints - 1), c, p);
  return c;
}

}  // namespace

CycleCurves normaliseCycles(const std::vector<double>& time, const Eigen::MatrixXd& values,
                            const std::vector<mechanics::GaitWindow>& cycles, const std::string& source) {
  if (static_cast<Eigen::Index>(time.size()) != values.rows() || time.size() < 2)
    throw InputError(inputMessage(source, "cycles", fmt::format("at least two rows and one time per row ({} times, {} rows)", time.size(), values.rows())));
  if (!values.allFinite()) throw InputError(inputMessage(source, "cycles", "finite values"));
  if (cycles.empty()) throw InputError(inputMessage(source, "cycles", "at least one gait cycle within the data"));
  CycleCurves out;
  for (const auto& c : cycles) {
    if (!(c.start < c.end) || c.start < time.front() - kTimeSlack || c.end > time.back() + kTimeSlack)
      throw InputError(inputMessage(source, fmt::format("cycle {:.4f}–{:.4f} s", c.start, c.end),
                                    fmt::format("a cycle within the data's {:.4f}–{:.4f} s", time.front(), time.back())));
    out.cycles.push_back(c);
    out.perCycle.push_back(sampleCycle(time, values, c.start, c.end));
  }
  const double n = static_cast<double>(out.perCycle.size());
  out.mean = Eigen::MatrixXd::Zero(kCyclePoints, values.cols());
  for (const auto& c : out.perCycle) out.mean += c;
  out.mean /= n;
  out.sd = Eigen::MatrixXd::Constant(kCyclePoints, values.cols(), std::numeric_limits<double>::quiet_NaN());
  if (out.perCycle.size() > 1) {
    out.sd.setZero();
    for (const auto& c : out.perCycle) out.sd += (c - out.mean).array().square().matrix();
    out.sd = (out.sd / (n - 1)).array().sqrt().matrix();
  }
  return out;
}

std::vector<mechanics::GaitWindow> cyclesWithin(const std::vector<mechanics::GaitWindow>& windows, double from, double to) {
  std::vector<mechanics::GaitWindow> out;
  for (const auto& w : windows)
    if (w.start >= from - kTimeSlack && w.end <= to + kTimeSlack) out.push_back(w);
  return out;
}

Eigen::MatrixXd calcPoseSeries(const model::Model& model, model::Data& data, const Eigen::MatrixXd& q, const model::Frame& child,
                               const model::Frame& parent) {
  Eigen::MatrixXd out(q.rows(), 6);
  for (Eigen::Index f = 0; f < q.rows(); ++f) {
    data.q = q.row(f).transpose();
    mechanics::calcPositionKinematics(model, data);
    out.row(f) = mechanics::poseTranslationAndXyzAngles(mechanics::calcFramePose(model, data, child, parent)).transpose();
  }
  return out;
}

const std::vector<std::string>& cycleKinematicsComponents() {
  static const std::vector<std::string> names{"tx", "ty", "tz", "rx", "ry", "rz"};
  return names;
}

namespace {

/// SI → file units: mm for the translations, degrees for the angles.
double fileUnits(int component) { return component < 3 ? 1000.0 : kRadToDeg; }

}  // namespace

io::Table cycleKinematicsTable(const CycleCurves& poses) {
  const auto& names = cycleKinematicsComponents();
  if (poses.mean.cols() != 6) throw std::logic_error("cycleKinematicsTable: six pose components expected");
  std::vector<std::string> labels;
  for (const auto& c : names) labels.push_back(c + "_mean"), labels.push_back(c + "_sd");
  for (size_t i = 0; i < poses.perCycle.size(); ++i)
    for (const auto& c : names) labels.push_back(fmt::format("cycle{}_{}", i + 1, c));
  std::vector<double> percent(kCyclePoints);
  for (int p = 0; p < kCyclePoints; ++p) percent[static_cast<size_t>(p)] = p;
  io::Table t = io::makeTable("Cycle kinematics", labels, percent);
  t.timeLabel = "percent";
  t.inDegrees = true;
  // An SD of one cycle is undefined: written as 0 with the header's cycles=1 saying so (no NaN in .sto).
  const bool oneCycle = poses.perCycle.size() < 2;
  for (int c = 0; c < 6; ++c) {
    t.data.col(2 * c) = poses.mean.col(c) * fileUnits(c);
    t.data.col(2 * c + 1) = oneCycle ? Eigen::VectorXd::Zero(kCyclePoints) : Eigen::VectorXd(poses.sd.col(c) * fileUnits(c));
    for (size_t i = 0; i < poses.perCycle.size(); ++i)
      t.data.col(static_cast<Eigen::Index>(12 + 6 * i) + c) = poses.perCycle[i].col(c) * fileUnits(c);
  }
  t.header["cycles"] = std::to_string(poses.perCycle.size());
  std::string list;
  for (const auto& w : poses.cycles) list += fmt::format("{}{:.6g}-{:.6g}", list.empty() ? "" : " ", w.start, w.end);
  t.header["cycle_times"] = list;
  t.comments.push_back("units: mm (tx ty tz), degrees (rx ry rz, body-fixed x-y-z); percent of each cycle, linear interpolation; "
                       "sd: sample SD over the cycles (n - 1), 0 with one cycle");
  return t;
}

CycleReference readCycleReference(const std::string& path) {
  const io::Table t = io::readSto(path);
  if (t.rows() < 2) throw InputError(inputMessage(path, "data", "at least two rows"));
  const bool percent = t.timeLabel == "percent";
  std::vector<double> x = t.time;
  if (percent) {
    if (x.front() < -1e-6 || x.back() > 100 + 1e-6 || x.front() > 1e-6 || x.back() < 100 - 1e-6)
      throw InputError(inputMessage(path, "percent column", fmt::format("0 to 100 ({} to {})", x.front(), x.back())));
  } else {
    const double t0 = x.front(), t1 = x.back();
    for (double& v : x) v = 100 * (v - t0) / (t1 - t0);
  }
  Eigen::MatrixXd v(t.rows(), 6);
  const auto& names = cycleKinematicsComponents();
  for (int c = 0; c < 6; ++c) v.col(c) = t.data.col(t.requireColumn(names[static_cast<size_t>(c)])) / fileUnits(c);
  CycleReference ref{sampleCycle(x, v, 0, 100), path};
  return ref;
}

Eigen::VectorXd cycleRmsDifference(const CycleCurves& poses, const CycleReference& reference) {
  return ((poses.mean - reference.values).array().square().colwise().sum() / kCyclePoints).sqrt().transpose();
}

}  // namespace myoknee::study
