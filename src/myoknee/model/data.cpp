#include "myoknee/model/data.h"

#include <algorithm>

namespace myoknee::model {

Data::Data(const Model& model) : state(model.defaultState()), tree(model.matter(), model.defaultState()) {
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
  pathBodyForces.resize(nb);
  pathMobilityForces.resize(nu);
  pathGeneralizedForces.resize(nu);
  for (const auto& c : model.contacts()) contacts.emplace_back(model.contactMeshes()[c.castingMesh].mesh);
  contactOnCasting_G.assign(model.contacts().size(), SimTK::SpatialVec(SimTK::Vec3(0), SimTK::Vec3(0)));
  contactOnTarget_G = contactOnCasting_G;
  contactX_TC.assign(model.contacts().size(), Eigen::Isometry3d::Identity());
  size_t maxNodes = 0, maxWraps = 0;
  auto grow = [&](const GeometryPath& p) {
    maxNodes = std::max(maxNodes, p.points.size() + 2 * p.wraps.size());
    maxWraps = std::max(maxWraps, p.wraps.size());
  };
  for (const auto& l : model.ligaments()) grow(l.path);
  for (const auto& m : model.muscles()) grow(m.path);
  pathState.nodes.reserve(maxNodes);
  pathState.wrapped.reserve(maxWraps);
}

}  // namespace myoknee::model
