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

/// The pressure of casting triangle i hit at `hit` (from the casting triangle and the hit target
/// triangle), its state, its part of the stiffness K and of the resultants.
void accumulateTriangle(const ContactPairParameters& pair, const model::ContactMesh& casting, const model::ContactMesh& target,
                        const Eigen::Matrix3d& R_TC, const ContactOptions& options, int i, const Eigen::Vector3d& c,
                        const Eigen::Vector3d& n, const model::RayHit& hit, ContactPairState& state, Matrix6d& K,
                        Accumulator& total, std::array<Accumulator, model::kNumContactRegions>& regions) {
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
  if (!(r.pressure > 0)) return;

  // Resultants, total and per region.
  const Eigen::Vector3d f = -r.pressure * A * n;
  total.add(c, f, d, r.pressure, A, state.energy[i]);
  const std::uint8_t bits = casting.regions[i];
  for (int k = 0; k < model::kNumContactRegions; ++k)
    if (bits & (1u << k)) regions[k].add(c, f, d, r.pressure, A, state.energy[i]);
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

  // Chunks of casting triangles: each ray tries its cached triangle and its neighbours; the rest
  // of the chunk go to the BVH together (a coherent stream); then every triangle in order.
  constexpr int kChunk = model::MeshBvh::kMaxRays;
  std::array<Eigen::Vector3d, kChunk> origin, direction, queryOrigin, queryDirection;
  std::array<model::RayHit, kChunk> hits, coarse;
  std::array<bool, kChunk> found, coarseFound;
  std::array<int, kChunk> query;
  for (int i0 = 0; i0 < nc; i0 += kChunk) {
    const int n = std::min(kChunk, nc - i0);
    int nq = 0;
    for (int k = 0; k < n; ++k) {
      const int i = i0 + k;
      const Eigen::Vector3d& o = origin[k] = R_TC * casting.centers[i] + p_TC;
      const Eigen::Vector3d& dir = direction[k] = -(R_TC * casting.normals[i]);
      found[k] = false;
      query[k] = -1;
      const int prev = options.temporalCoherence ? state.hitTriangle[i] : -1;
      if (prev >= 0) {
        found[k] = tryTriangle(target, prev, o, dir, lo, hi, 0.0, hits[k]);
        for (int j = target.neighborStart[prev]; !found[k] && j < target.neighborStart[prev + 1]; ++j)
          found[k] = tryTriangle(target, target.neighbors[j], o, dir, lo, hi, 0.0, hits[k]);
        if (found[k]) ++state.coherentHits;
      }
      if (!found[k]) {
        ++state.bvhQueries;
        // Embree takes t ≥ 0: start the ray at d = min and shift the distance back.
        queryOrigin[nq] = o + lo * dir;
        queryDirection[nq] = dir;
        query[k] = nq++;
      }
    }
    target.bvh->intersectMany(nq, queryOrigin.data(), queryDirection.data(), 0.0, hi - lo, coarse.data(), coarseFound.data());
    for (int k = 0; k < n; ++k)
      if (query[k] >= 0 && coarseFound[query[k]])
        found[k] = tryTriangle(target, coarse[query[k]].triangle, origin[k], direction[k], lo - 1e-9, hi + 1e-9, 1e-4, hits[k]);

    for (int k = 0; k < n; ++k) {
      const int i = i0 + k;
      const Eigen::Vector3d& c = casting.centers[i];
      const Eigen::Vector3d& n_i = casting.normals[i];
      const model::RayHit& hit = hits[k];
      state.hitTriangle[i] = found[k] ? hit.triangle : -1;
      if (!found[k]) {
        state.depth[i] = state.pressure[i] = state.energy[i] = state.pressureSlope[i] = 0;
        state.depthGradient[i].setZero();
        continue;
      }
      accumulateTriangle(pair, casting, target, R_TC, options, i, c, n_i, hit, state, K, total, regions);
    }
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
