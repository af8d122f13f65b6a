#include "myoknee/muscle/path.h"

#include "myoknee/model/data.h"
#include "myoknee/model/function.h"
#include "myoknee/model/model.h"
#include "myoknee/model/tree_dynamics.h"

#include <algorithm>
#include <cmath>
#include <set>

namespace myoknee::muscle {

using SimTK::Vec3;

namespace {

/// Location of a path point in its body frame at the coordinates q.
Vec3 pointLocation(const PathPoint& pp, const Eigen::VectorXd& q) {
  if (!pp.moving()) return pp.p_B;
  Vec3 p_F = pp.p_F;
  for (int k = 0; k < 3; ++k)
    if (pp.location[k]) p_F[k] = pp.location[k]->calc(q[pp.locationCoordinate[k].value]);
  return pp.X_BF * p_F;
}

/// Rate of change of a moving point's body-frame location, ∂p_B/∂q · q̇.
Vec3 pointLocationRate(const PathPoint& pp, const Eigen::VectorXd& q, const Eigen::VectorXd& qdot) {
  Vec3 d_F(0);
  for (int k = 0; k < 3; ++k)
    if (pp.location[k]) {
      const int c = pp.locationCoordinate[k].value;
      d_F[k] = pp.location[k]->calc(q[c], 1) * qdot[c];
    }
  return pp.X_BF.R() * d_F;
}

bool active(const PathPoint& pp, const Eigen::VectorXd& q) {
  if (!pp.conditional()) return true;
  const double v = q[pp.coordinate.value];
  return v >= pp.rangeMin && v <= pp.rangeMax;
}

double nodesLength(const std::vector<PathNode>& nodes) {
  double L = 0;
  for (size_t s = 0; s + 1 < nodes.size(); ++s) {
    const bool arc = nodes[s].wrap >= 0 && nodes[s + 1].wrap == nodes[s].wrap;
    L += arc ? nodes[s].arcToNext : (nodes[s + 1].p_G - nodes[s].p_G).norm();
  }
  return L;
}

WrapResult wrapOver(const WrapObject& w, const PathWrap& pw, const Vec3& p_W, const Vec3& q_W) {
  switch (w.kind) {
    case WrapObject::Kind::Cylinder: return wrapCylinder(p_W, q_W, w.radii[0], w.quadrant);
    case WrapObject::Kind::Sphere: return wrapSphere(p_W, q_W, w.radii[0], w.quadrant);
    case WrapObject::Kind::Ellipsoid: return wrapEllipsoidOpenSim(p_W, q_W, w.radii, w.quadrant, pw.ellipsoidMethod);
    case WrapObject::Kind::Torus: return wrapTorus(p_W, q_W, w.radii[0], w.radii[1], w.quadrant);
  }
  return WrapResult{};
}

/// GeometryPath::applyWrapObjects on the active nodes (see path.h).
void applyWraps(const model::Model& model, const model::Data& data, const GeometryPath& path, PathState& out) {
  const int nw = static_cast<int>(path.wraps.size());
  std::array<int, 2> firstTwo{0, 1};
  std::array<WrapStatus, 2> status{WrapStatus::NoWrap, WrapStatus::NoWrap};
  const int iterations = nw < 2 ? 1 : path.wrapIterations;
  double lastLength = INFINITY;
  auto& nodes = out.nodes;
  for (int kk = 0; kk < iterations; ++kk) {
    for (int i = 0; i < nw; ++i) {
      const int w = i < 2 ? firstTwo[i] : i;
      const PathWrap& pw = path.wraps[w];
      const WrapObject& obj = model.wrapObjects()[pw.object];
      // Remove this wrap's tangent points from the current path.
      for (size_t j = 0; j < nodes.size(); ++j)
        if (nodes[j].wrap == w) { nodes.erase(nodes.begin() + j, nodes.begin() + j + 2); break; }
      out.wrapped[w] = 0;
      WrapStatus result = WrapStatus::NoWrap;
      if (obj.active) {
        // First and last active points of the range, found among the nodes.
        int first = -1, last = -1;
        for (int j = pw.rangeBegin; j <= pw.rangeEnd && first < 0; ++j)
          if (active(path.points[j], data.q)) first = j;
        for (int j = pw.rangeEnd; j >= pw.rangeBegin && last < 0; --j)
          if (active(path.points[j], data.q)) last = j;
        int start = -1, end = -1;
        for (size_t j = 0; j < nodes.size(); ++j) {
          if (nodes[j].point == first && first >= 0) start = static_cast<int>(j);
          if (nodes[j].point == last && last >= 0) end = static_cast<int>(j);
        }
        const auto& wbody = model.matter().getMobilizedBody(model.body(obj.body).mobod);
        const SimTK::Transform X_GW = wbody.getBodyTransform(data.state) * obj.X_BW;
        const SimTK::Transform X_WG = ~X_GW;
        WrapResult best;
        int bestSeg = -1;
        double minChange = INFINITY;
        for (int s = start; start >= 0 && s < end; ++s) {
          const PathNode &a = nodes[s], &b = nodes[s + 1];
          if (a.wrap >= 0 && b.wrap >= 0 && path.wraps[a.wrap].object == path.wraps[b.wrap].object) continue;
          const Vec3 p_W = X_WG * a.p_G, q_W = X_WG * b.p_G;
          const WrapResult r = wrapOver(obj, pw, p_W, q_W);
          if (r.status == WrapStatus::Mandatory) { best = r; bestSeg = s; result = r.status; break; }
          if (r.status == WrapStatus::Wrapped) {
            const double change = r.pathLength(p_W, q_W) - (q_W - p_W).norm();
            if (change < minChange) { minChange = change; best = r; bestSeg = s; }
          }
          if (bestSeg < 0) result = r.status;
        }
        if (bestSeg >= 0) {
          result = best.status;
          PathNode t1, t2;
          t1.body = t2.body = obj.body;
          t1.p_B = obj.X_BW * best.r1;
          t2.p_B = obj.X_BW * best.r2;
          t1.p_G = X_GW * best.r1;
          t2.p_G = X_GW * best.r2;
          t1.wrap = t2.wrap = w;
          t1.arcToNext = best.arcLength;
          nodes.insert(nodes.begin() + bestSeg + 1, t2);
          nodes.insert(nodes.begin() + bestSeg + 1, t1);
          out.wrapped[w] = 1;
        }
      }
      if (i < 2) status[i] = result;
    }
    const double length = nodesLength(nodes);
    if (std::abs(length - lastLength) < path.wrapTolerance) break;
    lastLength = length;
    // As OpenSim: if the first wrap missed and the second had a point inside it, swap them.
    if (kk == 0 && nw > 1 && status[0] == WrapStatus::NoWrap && status[1] == WrapStatus::InsideRadius)
      std::swap(firstTwo[0], firstTwo[1]);
  }
}

}  // namespace

void calcPathState(const model::Model& model, const model::Data& data, const GeometryPath& path, bool withSpeed,
                   PathState& out) {
  out.nodes.clear();
  out.wrapped.assign(path.wraps.size(), 0);
  const auto& matter = model.matter();
  for (size_t i = 0; i < path.points.size(); ++i) {
    const PathPoint& pp = path.points[i];
    if (!active(pp, data.q)) continue;
    PathNode n;
    n.body = pp.body;
    n.point = static_cast<int>(i);
    n.p_B = pointLocation(pp, data.q);
    n.p_G = matter.getMobilizedBody(model.body(pp.body).mobod).findStationLocationInGround(data.state, n.p_B);
    out.nodes.push_back(n);
  }
  if (!path.wraps.empty()) applyWraps(model, data, path, out);
  if (withSpeed) {
    for (PathNode& n : out.nodes) {
      const auto& mobod = matter.getMobilizedBody(model.body(n.body).mobod);
      n.v_G = mobod.findStationVelocityInGround(data.state, n.p_B);
      if (n.point >= 0 && path.points[n.point].moving())
        n.v_G += mobod.getBodyRotation(data.state) * pointLocationRate(path.points[n.point], data.q, data.qdot);
    }
  }
  out.length = nodesLength(out.nodes);
  out.lengtheningSpeed = 0;
  if (!withSpeed) return;
  for (size_t s = 0; s + 1 < out.nodes.size(); ++s) {
    const PathNode &a = out.nodes[s], &b = out.nodes[s + 1];
    if (a.wrap >= 0 && b.wrap == a.wrap) continue;
    const Vec3 d = b.p_G - a.p_G;
    const double len = d.norm();
    if (len > 0) out.lengtheningSpeed += SimTK::dot(d / len, b.v_G - a.v_G);
  }
}

void addInPathTension(const model::Model& model, const model::Data& data, const GeometryPath& path,
                      const PathState& ps, double tension, SimTK::Vector_<SimTK::SpatialVec>& bodyForces,
                      SimTK::Vector& mobilityForces) {
  if (tension == 0) return;
  const auto& matter = model.matter();
  const auto& nodes = ps.nodes;
  // Unit direction of the straight segment s → s+1, zero for arcs and degenerate segments.
  auto direction = [&](size_t s) {
    const PathNode &a = nodes[s], &b = nodes[s + 1];
    if (a.wrap >= 0 && b.wrap == a.wrap) return Vec3(0);
    const Vec3 d = b.p_G - a.p_G;
    const double len = d.norm();
    return len > 0 ? Vec3(d / len) : Vec3(0);
  };
  for (size_t i = 0; i < nodes.size(); ++i) {
    // Net force on node i: pulled toward both neighbours along straight segments.
    Vec3 f(0);
    if (i + 1 < nodes.size()) f += tension * direction(i);
    if (i > 0) f -= tension * direction(i - 1);
    const PathNode& n = nodes[i];
    const auto mobod = model.body(n.body).mobod;
    matter.addInStationForce(data.state, mobod, n.p_B, f, bodyForces);
    if (n.point >= 0 && path.points[n.point].moving()) {
      const PathPoint& pp = path.points[n.point];
      const Vec3 f_F = ~(matter.getMobilizedBody(mobod).getBodyRotation(data.state) * pp.X_BF.R()) * f;
      for (int k = 0; k < 3; ++k)
        if (pp.location[k]) {
          const int c = pp.locationCoordinate[k].value;
          mobilityForces[model.coordinates()[c].q] += f_F[k] * pp.location[k]->calc(data.q[c], 1);
        }
    }
  }
}

void calcMomentArms(const model::Model& model, model::Data& data, const GeometryPath& path, const PathState& ps,
                    Eigen::Ref<Eigen::VectorXd> momentArms) {
  data.pathBodyForces.setToZero();
  data.pathMobilityForces.setToZero();
  addInPathTension(model, data, path, ps, 1.0, data.pathBodyForces, data.pathMobilityForces);
  model::multiplyByJacobianTranspose(model.matter(), data.state, data.pathBodyForces, data.tree, data.pathGeneralizedForces);
  const auto& coords = model.coordinates();
  for (size_t i = 0; i < coords.size(); ++i)
    momentArms[static_cast<Eigen::Index>(i)] =
        data.pathGeneralizedForces[coords[i].q] + data.pathMobilityForces[coords[i].q];
}

std::vector<model::CoordinateId> spannedCoordinates(const model::Model& model, const GeometryPath& path) {
  const auto& matter = model.matter();
  std::set<int> bodies;
  for (const auto& p : path.points) bodies.insert(model.body(p.body).mobod);
  for (const auto& w : path.wraps) bodies.insert(model.body(model.wrapObjects()[w.object].body).mobod);
  std::set<int> moving;
  for (const auto& p : path.points)
    for (int k = 0; k < 3; ++k)
      if (p.location[k]) moving.insert(p.locationCoordinate[k].value);
  // True when mobilized body `b` is `ancestor` or lies below it.
  auto below = [&](SimTK::MobilizedBodyIndex b, SimTK::MobilizedBodyIndex ancestor) {
    while (true) {
      if (b == ancestor) return true;
      if (b == SimTK::GroundIndex) return false;
      b = matter.getMobilizedBody(b).getParentMobilizedBody().getMobilizedBodyIndex();
    }
  };
  std::vector<model::CoordinateId> out;
  const SimTK::State& s = model.defaultState();
  for (int c = 0; c < model.numCoordinates(); ++c) {
    const SimTK::QIndex q = model.coordinates()[c].q;
    SimTK::MobilizedBodyIndex owner;
    for (SimTK::MobilizedBodyIndex b(1); b < matter.getNumBodies(); ++b) {
      const auto& mb = matter.getMobilizedBody(b);
      if (q >= mb.getFirstQIndex(s) && q < mb.getFirstQIndex(s) + mb.getNumQ(s)) { owner = b; break; }
    }
    int inside = 0;
    for (int b : bodies) inside += below(SimTK::MobilizedBodyIndex(b), owner) ? 1 : 0;
    if ((inside > 0 && inside < static_cast<int>(bodies.size())) || moving.count(c)) out.push_back(model::CoordinateId{c});
  }
  return out;
}

}  // namespace myoknee::muscle
