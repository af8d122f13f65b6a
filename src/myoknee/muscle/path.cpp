#include "myoknee/muscle/path.h"

#include "myoknee/model/data.h"
#include "myoknee/model/model.h"

namespace myoknee::muscle {

void calcPathState(const model::Model& model, const model::Data& data, const GeometryPath& path, bool withSpeed,
                   PathState& out) {
  out.active.clear();
  out.p_G.clear();
  out.v_G.clear();
  for (size_t i = 0; i < path.points.size(); ++i) {
    const PathPoint& pp = path.points[i];
    if (pp.conditional()) {
      const double q = data.q[pp.coordinate.value];
      if (q < pp.rangeMin || q > pp.rangeMax) continue;
    }
    const auto& mobod = model.matter().getMobilizedBody(model.body(pp.body).mobod);
    out.active.push_back(static_cast<int>(i));
    out.p_G.push_back(mobod.findStationLocationInGround(data.state, pp.p_B));
    if (withSpeed) out.v_G.push_back(mobod.findStationVelocityInGround(data.state, pp.p_B));
  }
  out.length = 0;
  out.lengtheningSpeed = 0;
  for (size_t s = 0; s + 1 < out.p_G.size(); ++s) {
    const SimTK::Vec3 d = out.p_G[s + 1] - out.p_G[s];
    const double len = d.norm();
    out.length += len;
    if (withSpeed && len > 0) out.lengtheningSpeed += SimTK::dot(d / len, out.v_G[s + 1] - out.v_G[s]);
  }
}

void addInPathTension(const model::Model& model, const model::Data& data, const GeometryPath& path,
                      const PathState& ps, double tension, SimTK::Vector_<SimTK::SpatialVec>& bodyForces) {
  if (tension == 0) return;
  const auto& matter = model.matter();
  for (size_t s = 0; s + 1 < ps.p_G.size(); ++s) {
    const SimTK::Vec3 d = ps.p_G[s + 1] - ps.p_G[s];
    const double len = d.norm();
    if (len == 0) continue;
    const SimTK::Vec3 f = tension * d / len;  // pulls point s toward s+1 and s+1 toward s
    const PathPoint& a = path.points[ps.active[s]];
    const PathPoint& b = path.points[ps.active[s + 1]];
    matter.addInStationForce(data.state, model.body(a.body).mobod, a.p_B, f, bodyForces);
    matter.addInStationForce(data.state, model.body(b.body).mobod, b.p_B, -f, bodyForces);
  }
}

}  // namespace myoknee::muscle
