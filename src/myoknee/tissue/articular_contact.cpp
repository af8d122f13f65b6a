#include "myoknee/tissue/articular_contact.h"

#include "myoknee/tissue/contact_accumulator.h"

#include <algorithm>
#include <cmath>

namespace myoknee::tissue {
namespace {

using detail::Accumulator;

/// Tries one target triangle in double precision; true when it is hit within [lo, hi].
bool tryTriangle(const model::ContactMesh& target, int t, const Eigen::Vector3d& o, const Eigen::Vector3d& dir, double lo,
                 double hi, double slack, model::RayHit& hit) {
  const auto& tri = target.triangles[t];
  if (!model::intersectTriangle(o, dir, target.vertices[tri[0]], target.vertices[tri[1]], target.vertices[tri[2]], slack, hit))
    return false;
  if (hit.distance < lo || hit.distance > hi) return false;
  hit.triangle = t;
  return true;
}

}  // namespace

void calcArticularContact(const ContactPairParameters& pair, const model::ContactMesh& casting, const model::ContactMesh& target,
                          const Eigen::Isometry3d& X_TC, const ContactOptions& options, ContactPairState& state) {
  const int nc = casting.numTriangles();
  const Eigen::Matrix3d R_TC = X_TC.linear();
  const Eigen::Vector3d p_TC = X_TC.translation();
  const double lo = pair.minProximity, hi = pair.maxProximity;
  std::array<Accumulator, model::kNumContactRegions> regions;
  Accumulator total;
  Matrix6d K = Matrix6d::Zero();
  state.coherentHits = 0;
  state.bvhQueries = 0;

  for (int i = 0; i < nc; ++i) {
    const Eigen::Vector3d& c = casting.centers[i];
    const Eigen::Vector3d& n = casting.normals[i];
    const Eigen::Vector3d o = R_TC * c + p_TC;
    const Eigen::Vector3d dir = -(R_TC * n);

    // Cached triangle, then its neighbours, then the BVH.
    model::RayHit hit;
    bool found = false;
    const int prev = options.temporalCoherence ? state.hitTriangle[i] : -1;
    if (prev >= 0) {
      found = tryTriangle(target, prev, o, dir, lo, hi, 0.0, hit);
      for (int k = target.neighborStart[prev]; !found && k < target.neighborStart[prev + 1]; ++k)
        found = tryTriangle(target, target.neighbors[k], o, dir, lo, hi, 0.0, hit);
      if (found) ++state.coherentHits;
    }
    if (!found) {
      ++state.bvhQueries;
      // Embree takes t ≥ 0: start the ray at d = min and shift the distance back.
      model::RayHit coarse;
      if (target.bvh->intersect(o + lo * dir, dir, 0.0, hi - lo, coarse))
        found = tryTriangle(target, coarse.triangle, o, dir, lo - 1e-9, hi + 1e-9, 1e-4, hit);
    }
    state.hitTriangle[i] = found ? hit.triangle : -1;
    if (!found) {
      state.depth[i] = state.pressure[i] = state.energy[i] = state.pressureSlope[i] = 0;
      state.depthGradient[i].setZero();
      continue;
    }

    // Pressure from the casting triangle and the hit target triangle.
    const double d = hit.distance;
    const FoundationResponse r =
        foundationResponse(pair.law, pair.lumped, casting.elasticModulus, casting.poissonsRatio, casting.thickness[i],
                           target.elasticModulus, target.poissonsRatio, target.thickness[hit.triangle], d);
    const double A = casting.areas[i];
    state.depth[i] = d;
    state.pressure[i] = r.pressure;
    state.energy[i] = r.energyDensity * A;
    state.pressureSlope[i] = r.stiffness;
    if (options.stiffness) {
      const Eigen::Vector3d m = R_TC.transpose() * target.normals[hit.triangle];
      const double D = m.dot(n);
      const Eigen::Vector3d x = c - d * n;
      Vector6d g;
      g << x.cross(m) / D, m / D;
      state.depthGradient[i] = g;
      if (r.stiffness > 0) {
        Vector6d w;
        w << -c.cross(n), -n;
        K.noalias() += (r.stiffness * A) * w * g.transpose();
      }
    } else {
      state.depthGradient[i].setZero();
    }
    if (!(r.pressure > 0)) continue;

    // Resultants, total and per region.
    const Eigen::Vector3d f = -r.pressure * A * n;
    total.add(c, f, d, r.pressure, A, state.energy[i]);
    const std::uint8_t bits = casting.regions[i];
    for (int k = 0; k < model::kNumContactRegions; ++k)
      if (bits & (1u << k)) regions[k].add(c, f, d, r.pressure, A, state.energy[i]);
  }
  total.finish(state.total);
  for (int k = 0; k < model::kNumContactRegions; ++k) regions[k].finish(state.regional[k]);
  state.stiffness = K;
}

Vector6d contactWrenchOnTarget(const Eigen::Isometry3d& X_TC, const Eigen::Vector3d& moment_C,
                               const Eigen::Vector3d& force_C) {
  const Eigen::Matrix3d R = X_TC.linear();
  const Eigen::Vector3d F_T = -(R * force_C);
  // −(moment about C's origin) re-expressed, shifted from C's origin to T's: M_T = p_TC × F + R·M.
  const Eigen::Vector3d M_T = -(R * moment_C) + X_TC.translation().cross(F_T);
  Vector6d w;
  w << M_T, F_T;
  return w;
}

}  // namespace myoknee::tissue
