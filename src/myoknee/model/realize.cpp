#include "myoknee/model/realize.h"

namespace myoknee::model {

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

}  // namespace myoknee::model
