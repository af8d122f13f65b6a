#include "myoknee/mechanics/kinematics.h"

#include "myoknee/error.h"
#include "myoknee/io/degrees_rule.h"
#include "myoknee/model/tree_dynamics.h"
#include "myoknee/units.h"

#include <fmt/format.h>

#include <cmath>

namespace myoknee::mechanics {

namespace {

/// The column of `table` holding coordinate `name`, or -1.
int findCoordinateColumn(const Table& table, const model::Coordinate& c) {
  int col = table.column(c.name);
  if (col < 0) col = table.column("/jointset/" + c.joint + "/" + c.name + "/value");
  return col;
}

}  // namespace

namespace {
// Largest plausible |angle| (rad, two turns) and |translation| (m) of a coordinate in a file.
constexpr double kMaxPlausibleAngle = 4 * kPi;
constexpr double kMaxPlausibleTranslation = 100.0;
constexpr double kMaxPlausibleCoupled = 1000.0;
}  // namespace

Eigen::MatrixXd coordinatesFromTable(const Model& model, const Table& table) {
  Eigen::MatrixXd q(table.rows(), model.numCoordinates());
  const io::DegreesRule rule = io::degreesRule(table);
  // A coupler's dependent coordinate missing from the file (e.g. a 1-DoF knee's coupled patella
  // flexion, in coordinates of the 12-DoF model) follows from its independent one.
  std::vector<const model::Coupler*> fill;
  for (int i = 0; i < model.numCoordinates(); ++i) {
    const auto& c = model.coordinates()[i];
    const int col = findCoordinateColumn(table, c);
    if (col < 0) {
      const model::Coupler* coupler = nullptr;
      for (const auto& k : model.couplers())
        if (k.dependent.value == i) coupler = &k;
      if (coupler) {
        fill.push_back(coupler);
        continue;
      }
      if (!c.locked)
        throw InputError(inputMessage(table.source, "column labels",
            fmt::format("no column for coordinate '{}' of model '{}'", c.name, model.name())));
      q.col(i).setConstant(c.defaultValue);
      continue;
    }
    // Degrees by the file's rule (io/degrees_rule.h): OpenSim 4 leaves Coupled coordinates
    // unconverted; OpenSim 3.x files (ps/ik) converted those declared rotational.
    const bool converted = table.inDegrees && io::inDegreesUnder(rule, c.motionType, c.opensim4MotionType);
    q.col(i) = table.data.col(col) * (converted ? kDegToRad : 1.0);
    // Plausibility: an angle beyond two turns or a translation beyond a lab's size is a unit error
    // (degrees written with inDegrees=no, mm as m) or garbage; refused, naming the column and time.
    // Unconverted coupled coordinates are of no fixed unit, so only garbage is caught.
    const model::MotionType type = rule == io::DegreesRule::OpenSim4 ? c.opensim4MotionType : c.motionType;
    const bool rotational = type == model::MotionType::Rotational;
    const bool coupled = type == model::MotionType::Coupled;
    const double bound = rotational ? kMaxPlausibleAngle : coupled ? kMaxPlausibleCoupled : kMaxPlausibleTranslation;
    for (Eigen::Index r = 0; r < q.rows(); ++r) {
      const double v = q(r, i);
      if (std::abs(v) <= bound) continue;
      const std::string where = fmt::format("column '{}', time {}", table.labels[static_cast<size_t>(col)], table.time[static_cast<size_t>(r)]);
      if (coupled)
        throw InputError(inputMessage(table.source, where, fmt::format("{:.6g} is not a plausible coordinate value (beyond ±{})", v,
                                                                       kMaxPlausibleCoupled)));
      if (rotational)
        throw InputError(inputMessage(table.source, where,
            fmt::format("{:.6g} {} is not a plausible angle (beyond ±{:.0f} degrees){}", table.data(r, col),
                        table.inDegrees ? "degrees" : "rad", kMaxPlausibleAngle * kRadToDeg,
                        table.inDegrees ? "" : "; the header says inDegrees=no: were degrees written as radians?")));
      throw InputError(inputMessage(table.source, where,
          fmt::format("{:.6g} m is not a plausible translation (beyond ±{} m)", v, kMaxPlausibleTranslation)));
    }
  }
  for (const model::Coupler* k : fill)
    for (Eigen::Index r = 0; r < q.rows(); ++r) q(r, k->dependent.value) = k->scale * k->function->calc(q(r, k->independent.value));
  return q;
}


void calcMarkerPositions(const Model& model, Data& data) {
  const auto& markers = model.markers();
  for (size_t i = 0; i < markers.size(); ++i) {
    const auto& mobod = model.matter().getMobilizedBody(model.body(markers[i].body).mobod);
    data.markers_G[i] = mobod.findStationLocationInGround(data.state, markers[i].p_BM);
  }
}

void calcMarkerJacobian(const Model& model, Data& data) {
  for (unsigned m = 0; m < data.markerBodies_.size(); ++m)
    model::calcStationJacobianRows(model.matter(), data.state, data.markerBodies_[m], data.markerStations_[m], data.tree,
                                   static_cast<int>(3 * m), data.stationJacobian_);
  const auto& coords = model.coordinates();
  for (int r = 0; r < data.stationJacobian_.nrow(); ++r)
    for (size_t c = 0; c < coords.size(); ++c)
      data.markerJacobian(r, static_cast<Eigen::Index>(c)) = data.stationJacobian_(r, coords[c].q);
}

SimTK::Transform getBodyTransform(const Model& model, const Data& data, model::BodyId body) {
  return model.matter().getMobilizedBody(model.body(body).mobod).getBodyTransform(data.state);
}

}  // namespace myoknee::mechanics
