#include "myoknee/mechanics/inverse_dynamics_trial.h"

#include "myoknee/error.h"
#include "myoknee/mechanics/kinematics.h"
#include "myoknee/signal/opensim_filter.h"
#include "myoknee/units.h"

#include <fmt/format.h>

namespace myoknee::mechanics {

namespace {

/// The column of `table` holding coordinate `name`, or -1.
int findCoordinateColumn(const io::Table& table, const model::Coordinate& c) {
  int col = table.column(c.name);
  if (col < 0) col = table.column("/jointset/" + c.joint + "/" + c.name + "/value");
  return col;
}

}  // namespace

Eigen::MatrixXd coordinatesFromTable(const Model& model, const io::Table& table) {
  Eigen::MatrixXd q(table.rows(), model.numCoordinates());
  for (int i = 0; i < model.numCoordinates(); ++i) {
    const auto& c = model.coordinates()[i];
    const int col = findCoordinateColumn(table, c);
    if (col < 0) {
      if (!c.locked)
        throw InputError(inputMessage(table.source, "column labels",
            fmt::format("no column for coordinate '{}' of model '{}'", c.name, model.name())));
      q.col(i).setConstant(c.defaultValue);
      continue;
    }
    const double scale = (table.inDegrees && c.motionType == model::MotionType::Rotational) ? kDegToRad : 1.0;
    q.col(i) = table.data.col(col) * scale;
  }
  return q;
}

io::Table runInverseDynamicsTrial(const Model& model, const io::Table& coordinates, const ExternalLoadSet* loads,
                                  const InverseDynamicsTrialSettings& settings) {
  const Eigen::MatrixXd q = coordinatesFromTable(model, coordinates);

  // The output times: the coordinate samples in the range (as OpenSim's tool writes them).
  std::vector<double> at;
  for (double t : coordinates.time)
    if (t >= settings.startTime - 1e-9 && t <= settings.endTime + 1e-9) at.push_back(t);
  if (at.empty())
    throw InputError(inputMessage(coordinates.source, "",
        fmt::format("time range {}–{} s holds no sample of the coordinates ({}–{} s)", settings.startTime,
                    settings.endTime, coordinates.time.front(), coordinates.time.back())));
  if (loads && (at.front() < loads->startTime() - 1e-9 || at.back() > loads->endTime() + 1e-9))
    throw InputError(inputMessage(loads->file(), "",
        fmt::format("external loads cover {}–{} s, but inverse dynamics needs {}–{} s", loads->startTime(),
                    loads->endTime(), at.front(), at.back())));

  const signal::SplinedKinematics k = signal::splineKinematicsLikeOpenSim(coordinates.time, q, settings.lowpassCutoff, at);

  io::Table out;
  out.name = "Inverse Dynamics Generalized Forces";
  out.inDegrees = false;
  for (const auto& c : model.coordinates())
    out.labels.push_back(c.name + (c.motionType == model::MotionType::Rotational ? "_moment" : "_force"));
  out.time = at;
  out.data.resize(static_cast<Eigen::Index>(at.size()), model.numCoordinates());

  model::Data data(model);
  std::vector<BodyLoad> bodyLoads;
  bodyLoads.reserve(loads ? loads->size() : 0);
  for (size_t r = 0; r < at.size(); ++r) {
    data.q = k.q.row(r).transpose();
    data.qdot = k.qdot.row(r).transpose();
    data.qddot = k.qddot.row(r).transpose();
    bodyLoads.clear();
    if (loads) {
      calcPositionKinematics(model, data);
      loads->calcLoads(model, data, at[r], bodyLoads);
    }
    calcInverseDynamics(model, data, bodyLoads, settings.forces);
    out.data.row(static_cast<Eigen::Index>(r)) = data.tau.transpose();
  }
  return out;
}

}  // namespace myoknee::mechanics
