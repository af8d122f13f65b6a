#include "myoknee/model/tree_dynamics.h"

#include <cassert>

namespace myoknee::model {
namespace {

using SimTK::MobilizedBodyIndex;
using SimTK::SpatialVec;
using SimTK::Vec3;

double dot(const SpatialVec& h, const SpatialVec& z) { return SimTK::dot(h[0], z[0]) + SimTK::dot(h[1], z[1]); }

/// The hinge columns of every mobility at the current pose.
void gatherH(const SimTK::SimbodyMatterSubsystem& matter, const SimTK::State& state, TreeWorkspace& ws) {
  for (size_t b = 1; b < ws.parent.size(); ++b) {
    const SimTK::MobilizedBody& mb = matter.getMobilizedBody(MobilizedBodyIndex(static_cast<int>(b)));
    for (int k = 0; k < ws.numU[b]; ++k) ws.H[static_cast<size_t>(ws.firstU[b] + k)] = mb.getHCol(state, SimTK::MobilizerUIndex(k));
  }
}

/// ws.a = J·u̇ per body, base to tip (Coriolis terms left out).
void accelerations(const SimTK::SimbodyMatterSubsystem& matter, const SimTK::State& state, const SimTK::Vector& udot,
                   TreeWorkspace& ws) {
  ws.a[0] = SpatialVec(Vec3(0), Vec3(0));
  for (size_t b = 1; b < ws.parent.size(); ++b) {
    const size_t p = static_cast<size_t>(ws.parent[b]);
    const SpatialVec& A_P = ws.a[p];
    SpatialVec A = A_P;
    if (p != 0) {
      const Vec3 r = matter.getMobilizedBody(MobilizedBodyIndex(static_cast<int>(b))).getBodyOriginLocation(state) -
                     matter.getMobilizedBody(MobilizedBodyIndex(static_cast<int>(p))).getBodyOriginLocation(state);
      A[1] += A_P[0] % r;
    }
    for (int k = 0; k < ws.numU[b]; ++k) {
      const int u = ws.firstU[b] + k;
      A += ws.H[static_cast<size_t>(u)] * udot[u];
    }
    ws.a[b] = A;
  }
}

/// Inertial force (moment about the origin, force; ground) of body b at spatial acceleration A.
SpatialVec inertialForce(const SimTK::MobilizedBody& mb, const SimTK::State& state, const SpatialVec& A) {
  const SimTK::MassProperties& mp = mb.getBodyMassProperties(state);
  const SimTK::Rotation& R = mb.getBodyRotation(state);
  const double m = mp.getMass();
  const Vec3 c = R * mp.getMassCenter();
  const Vec3 Ia = R * (mp.calcInertia() * (~R * A[0]));
  return SpatialVec(Ia + m * (c % A[1]), m * (A[1] + A[0] % c));
}

/// Tip to base: ws.z[b] holds its subtree's force at b's origin on entry (own force) and after
/// (with the children's shifted in); out[u] = H_uᵀ·z − mobility force.
void accumulate(const SimTK::SimbodyMatterSubsystem& matter, const SimTK::State& state, const SimTK::Vector* mobility,
                TreeWorkspace& ws, SimTK::Vector& out) {
  for (size_t b = ws.parent.size() - 1; b >= 1; --b) {
    const SpatialVec& z = ws.z[b];
    for (int k = 0; k < ws.numU[b]; ++k) {
      const int u = ws.firstU[b] + k;
      out[u] = dot(ws.H[static_cast<size_t>(u)], z) - (mobility ? (*mobility)[u] : 0.0);
    }
    const size_t p = static_cast<size_t>(ws.parent[b]);
    if (p == 0) continue;
    const Vec3 r = matter.getMobilizedBody(MobilizedBodyIndex(static_cast<int>(b))).getBodyOriginLocation(state) -
                   matter.getMobilizedBody(MobilizedBodyIndex(static_cast<int>(p))).getBodyOriginLocation(state);
    ws.z[p][0] += z[0] + r % z[1];
    ws.z[p][1] += z[1];
  }
}

/// fn(u, column) for every mobility u that moves `body`: the spatial velocity (ω, v of the point
/// station_B) per unit u. The other columns are zero.
template <class Fn>
void forEachChainColumn(const SimTK::SimbodyMatterSubsystem& matter, const SimTK::State& state, MobilizedBodyIndex body,
                        const Vec3& station_B, const TreeWorkspace& ws, Fn fn) {
  const Vec3 p_G = matter.getMobilizedBody(body).findStationLocationInGround(state, station_B);
  for (int b = body; b > 0; b = ws.parent[static_cast<size_t>(b)]) {
    const SimTK::MobilizedBody& mb = matter.getMobilizedBody(MobilizedBodyIndex(b));
    const Vec3 r = p_G - mb.getBodyOriginLocation(state);
    for (int k = 0; k < ws.numU[static_cast<size_t>(b)]; ++k) {
      const SpatialVec h = mb.getHCol(state, SimTK::MobilizerUIndex(k));
      fn(ws.firstU[static_cast<size_t>(b)] + k, SpatialVec(h[0], h[1] + h[0] % r));
    }
  }
}

void sizeLike(SimTK::Vector& v, int n) {
  if (v.size() != n) v.resize(n);
}

}  // namespace

TreeWorkspace::TreeWorkspace(const SimTK::SimbodyMatterSubsystem& matter, const SimTK::State& state) {
  const int nb = matter.getNumBodies();
  const int nu = state.getNU();
  z.resize(static_cast<size_t>(nb));
  a.resize(static_cast<size_t>(nb));
  H.resize(static_cast<size_t>(nu));
  parent.assign(static_cast<size_t>(nb), -1);
  firstU.assign(static_cast<size_t>(nb), 0);
  numU.assign(static_cast<size_t>(nb), 0);
  bodyOfU.assign(static_cast<size_t>(nu), 0);
  for (int b = 1; b < nb; ++b) {
    const SimTK::MobilizedBody& mb = matter.getMobilizedBody(MobilizedBodyIndex(b));
    parent[static_cast<size_t>(b)] = mb.getParentMobilizedBody().getMobilizedBodyIndex();
    assert(parent[static_cast<size_t>(b)] < b);  // Simbody numbers parents first
    firstU[static_cast<size_t>(b)] = mb.getFirstUIndex(state);
    numU[static_cast<size_t>(b)] = mb.getNumU(state);
    for (int k = 0; k < mb.getNumU(state); ++k) bodyOfU[static_cast<size_t>(mb.getFirstUIndex(state) + k)] = b;
  }
  unitUdot.resize(nu);
  unitUdot.setToZero();
  column.resize(nu);
}

void multiplyByJacobianTranspose(const SimTK::SimbodyMatterSubsystem& matter, const SimTK::State& state,
                                 const SimTK::Vector_<SpatialVec>& F_G, TreeWorkspace& ws, SimTK::Vector& f) {
  sizeLike(f, state.getNU());
  gatherH(matter, state, ws);
  for (size_t b = 1; b < ws.parent.size(); ++b) ws.z[b] = F_G[static_cast<int>(b)];
  accumulate(matter, state, nullptr, ws, f);
}

void calcResidualForce(const SimTK::SimbodyMatterSubsystem& matter, const SimTK::State& state,
                       const SimTK::Vector& mobilityForces, const SimTK::Vector_<SpatialVec>& bodyForces,
                       const SimTK::Vector& udot, TreeWorkspace& ws, SimTK::Vector& residual) {
  sizeLike(residual, state.getNU());
  gatherH(matter, state, ws);
  accelerations(matter, state, udot, ws);
  for (size_t b = 1; b < ws.parent.size(); ++b) {
    const MobilizedBodyIndex mbx(static_cast<int>(b));
    ws.z[b] = inertialForce(matter.getMobilizedBody(mbx), state, ws.a[b]) +
              matter.getTotalCentrifugalForces(state, mbx) - bodyForces[static_cast<int>(b)];
  }
  accumulate(matter, state, &mobilityForces, ws, residual);
}

void calcMassMatrixBlock(const SimTK::SimbodyMatterSubsystem& matter, const SimTK::State& state,
                         const std::vector<int>& us, TreeWorkspace& ws, Eigen::Ref<Eigen::MatrixXd> block) {
  assert(block.rows() == static_cast<Eigen::Index>(us.size()) && block.cols() == block.rows());
  gatherH(matter, state, ws);
  for (size_t j = 0; j < us.size(); ++j) {
    ws.unitUdot[us[j]] = 1;
    accelerations(matter, state, ws.unitUdot, ws);
    ws.unitUdot[us[j]] = 0;
    for (size_t b = 1; b < ws.parent.size(); ++b)
      ws.z[b] = inertialForce(matter.getMobilizedBody(MobilizedBodyIndex(static_cast<int>(b))), state, ws.a[b]);
    accumulate(matter, state, nullptr, ws, ws.column);
    for (size_t i = 0; i < us.size(); ++i)
      block(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = ws.column[us[i]];
  }
}

void calcFrameJacobianRow(const SimTK::SimbodyMatterSubsystem& matter, const SimTK::State& state,
                          MobilizedBodyIndex body, const Vec3& station_B, TreeWorkspace& ws, int row,
                          SimTK::Matrix_<SpatialVec>& J) {
  assert(J.ncol() == state.getNU() && row < J.nrow());
  for (int u = 0; u < J.ncol(); ++u) J(row, u) = SpatialVec(Vec3(0), Vec3(0));
  forEachChainColumn(matter, state, body, station_B, ws, [&](int u, const SpatialVec& col) { J(row, u) = col; });
}

void calcStationJacobianRows(const SimTK::SimbodyMatterSubsystem& matter, const SimTK::State& state,
                             MobilizedBodyIndex body, const Vec3& station_B, TreeWorkspace& ws, int firstRow, SimTK::Matrix& J) {
  assert(J.ncol() == state.getNU() && firstRow + 2 < J.nrow());
  for (int a = 0; a < 3; ++a)
    for (int u = 0; u < J.ncol(); ++u) J(firstRow + a, u) = 0;
  forEachChainColumn(matter, state, body, station_B, ws, [&](int u, const SpatialVec& col) {
    for (int a = 0; a < 3; ++a) J(firstRow + a, u) = col[1][a];
  });
}

}  // namespace myoknee::model
