#include "myoknee/mechanics/external_loads.h"

#include "myoknee/error.h"
#include "myoknee/mechanics/kinematics.h"

#include <fmt/format.h>

#include <algorithm>

namespace myoknee::mechanics {

double ExternalLoadSet::Channel::calc(double time) const {
  if (!spline.empty()) return spline.calc(time, 0);
  if (v.size() == 1) return v[0];
  // OpenSim's PiecewiseLinearFunction: linear between samples, end segments extended.
  const auto it = std::upper_bound(t.begin(), t.end(), time);
  size_t i = it == t.begin() ? 0 : static_cast<size_t>(it - t.begin()) - 1;
  i = std::min(i, t.size() - 2);
  return v[i] + (v[i + 1] - v[i]) * (time - t[i]) / (t[i + 1] - t[i]);
}

ExternalLoadSet::ExternalLoadSet(const Model& model, const io::ExternalLoads& loads) : file_(loads.file) {
  const Table& d = loads.data;
  if (d.time.empty()) throw InputError(inputMessage(loads.dataFile, "", "external loads data file has no rows"));
  t0_ = d.time.front();
  t1_ = d.time.back();
  auto body = [&](const std::string& name, const io::ExternalForceSpec& f, const char* element) {
    if (auto id = model.findBody(name)) return *id;
    throw InputError(inputMessage(loads.file, fmt::format("ExternalForce '{}' <{}>", f.name, element),
                                  fmt::format("body '{}' does not exist in model '{}'", name, model.name())));
  };
  auto channel = [&](int column) {
    Channel c;
    std::vector<double> v(d.data.rows());
    for (Eigen::Index r = 0; r < d.data.rows(); ++r) v[r] = d.data(r, column);
    if (v.size() > 3) c.spline = model::GCVSpline(3, d.time, v);
    else { c.t = d.time; c.v = v; }
    return c;
  };
  for (const auto& f : loads.forces) {
    if (!f.enabled) continue;
    const bool resolved = f.forceColumns[0] >= 0 && (!f.hasPoint() || f.pointColumns[0] >= 0) && (!f.hasTorque() || f.torqueColumns[0] >= 0);
    if (!resolved)
      throw InputError(inputMessage(loads.file, fmt::format("ExternalForce '{}'", f.name),
                                    "data columns not resolved (io::resolveExternalForceColumns)"));
    Force F;
    F.appliedTo = body(f.appliedToBody, f, "applied_to_body");
    F.forceFrame = body(f.forceExpressedIn.empty() ? "ground" : f.forceExpressedIn, f, "force_expressed_in_body");
    F.pointFrame = body(f.pointExpressedIn.empty() ? "ground" : f.pointExpressedIn, f, "point_expressed_in_body");
    F.hasPoint = f.hasPoint();
    F.hasTorque = f.hasTorque();
    for (int k = 0; k < 3; ++k) {
      F.force[k] = channel(f.forceColumns[k]);
      if (F.hasPoint) F.point[k] = channel(f.pointColumns[k]);
      if (F.hasTorque) F.torque[k] = channel(f.torqueColumns[k]);
    }
    forces_.push_back(std::move(F));
  }
}

void ExternalLoadSet::calcLoads(const Model& model, const Data& data, double t, std::vector<BodyLoad>& out) const {
  out.resize(forces_.size());
  auto pose = [&](model::BodyId b) { return getBodyTransform(model, data, b); };
  for (size_t i = 0; i < forces_.size(); ++i) {
    const Force& F = forces_[i];
    BodyLoad& L = out[i];
    L.body = F.appliedTo;
    const SimTK::Transform X_GF = pose(F.forceFrame);
    const SimTK::Transform X_GB = pose(F.appliedTo);
    L.force_G = X_GF.R() * SimTK::Vec3(F.force[0].calc(t), F.force[1].calc(t), F.force[2].calc(t));
    L.torque_G = F.hasTorque ? X_GF.R() * SimTK::Vec3(F.torque[0].calc(t), F.torque[1].calc(t), F.torque[2].calc(t)) : SimTK::Vec3(0);
    if (F.hasPoint) {
      const SimTK::Vec3 p_G = pose(F.pointFrame) * SimTK::Vec3(F.point[0].calc(t), F.point[1].calc(t), F.point[2].calc(t));
      L.p_BP = ~X_GB * p_G;
    } else {
      L.p_BP = SimTK::Vec3(0);  // OpenSim applies a force without a point at the body origin
    }
  }
}

}  // namespace myoknee::mechanics
