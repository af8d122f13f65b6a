#include "myoknee/mechanics/inverse_dynamics_trial.h"

#include "myoknee/error.h"
#include "myoknee/mechanics/kinematics.h"
#include "myoknee/signal/opensim_filter.h"
#include "myoknee/units.h"

#include <fmt/format.h>

namespace myoknee::mechanics {

io::Table runInverseDynamicsTrial(const Model& model, const io::Table& coordinates, const ExternalLoadSet* loads,
                                  const InverseDynamicsTrialSettings& settings) {
  const Eigen::MatrixXd q = coordinatesFromTable(model, coordinates);

  // The output times: the rows OpenSim's tool solves (signal::outputTimesLikeOpenSim).
  const std::vector<double> at =
      signal::outputTimesLikeOpenSim(coordinates.time, settings.lowpassCutoff, settings.startTime, settings.endTime);
  if (at.empty())
    throw InputError(inputMessage(coordinates.source, "",
        fmt::format("time range {}–{} s holds no sample of the coordinates ({}–{} s)", settings.startTime,
                    settings.endTime, coordinates.time.front(), coordinates.time.back())));
  // OpenSim's resampled rows may lie a round-off before the data (and its splines extrapolate the
  // loads there): half a coordinate sample is accepted, more is an error.
  const double slack = coordinates.time.size() > 1 ? 0.5 * (coordinates.time[1] - coordinates.time[0]) : 1e-9;
  if (loads && (at.front() < loads->startTime() - slack || at.back() > loads->endTime() + slack))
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
