#include "myoknee/mechanics/kinematics.h"

namespace myoknee::mechanics {

void applyCouplers(const Model& model, Eigen::Ref<Eigen::VectorXd> q) {
  for (const auto& c : model.couplers())
    q[c.dependent.value] = c.scale * c.function->calc(q[c.independent.value]);
}

void calcPositionKinematics(const Model& model, Data& data) {
  SimTK::Vector& qs = data.state.updQ();
  const auto& coords = model.coordinates();
  for (size_t i = 0; i < coords.size(); ++i) qs[coords[i].q] = data.q[static_cast<Eigen::Index>(i)];
  model.system().realize(data.state, SimTK::Stage::Position);
}

void calcVelocityKinematics(const Model& model, Data& data) {
  SimTK::Vector& us = data.state.updU();
  const auto& coords = model.coordinates();
  for (size_t i = 0; i < coords.size(); ++i) us[coords[i].q] = data.qdot[static_cast<Eigen::Index>(i)];
  calcPositionKinematics(model, data);
  model.system().realize(data.state, SimTK::Stage::Velocity);
}

void calcMarkerPositions(const Model& model, Data& data) {
  const auto& markers = model.markers();
  for (size_t i = 0; i < markers.size(); ++i) {
    const auto& mobod = model.matter().getMobilizedBody(model.body(markers[i].body).mobod);
    data.markers_G[i] = mobod.findStationLocationInGround(data.state, markers[i].p_BM);
  }
}

void calcMarkerJacobian(const Model& model, Data& data) {
  model.matter().calcStationJacobian(data.state, data.markerBodies_, data.markerStations_, data.stationJacobian_);
  const auto& coords = model.coordinates();
  for (int r = 0; r < data.stationJacobian_.nrow(); ++r)
    for (size_t c = 0; c < coords.size(); ++c)
      data.markerJacobian(r, static_cast<Eigen::Index>(c)) = data.stationJacobian_(r, coords[c].q);
}

SimTK::Transform getBodyTransform(const Model& model, const Data& data, model::BodyId body) {
  return model.matter().getMobilizedBody(model.body(body).mobod).getBodyTransform(data.state);
}

}  // namespace myoknee::mechanics
