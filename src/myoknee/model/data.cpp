#include "myoknee/model/data.h"

#include <algorithm>

namespace myoknee::model {

Data::Data(const Model& model) : state(model.defaultState()) {
  const int nc = model.numCoordinates();
  const int nm = model.numMarkers();
  const int nb = model.matter().getNumBodies();
  const int nu = state.getNU();
  q = Eigen::VectorXd::Zero(nc);
  for (int i = 0; i < nc; ++i) q[i] = model.coordinates()[i].defaultValue;
  qdot = Eigen::VectorXd::Zero(nc);
  qddot = Eigen::VectorXd::Zero(nc);
  markers_G.assign(nm, SimTK::Vec3(0));
  markerJacobian = Eigen::MatrixXd::Zero(3 * nm, nc);
  bodyForces.resize(nb);
  mobilityForces.resize(nu);
  knownUdot.resize(nu);
  residual.resize(nu);
  tau = Eigen::VectorXd::Zero(nc);
  for (const auto& mk : model.markers()) {
    markerBodies_.push_back(model.body(mk.body).mobod);
    markerStations_.push_back(mk.p_BM);
  }
  stationJacobian_.resize(3 * nm, nu);
  size_t maxPoints = 0;
  for (const auto& l : model.ligaments()) maxPoints = std::max(maxPoints, l.path.points.size());
  pathState.p_G.reserve(maxPoints);
  pathState.v_G.reserve(maxPoints);
  pathState.active.reserve(maxPoints);
}

}  // namespace myoknee::model
