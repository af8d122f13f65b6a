// Our tree recursions (model/tree_dynamics.h) against the Simbody calls they replace, at random
// poses, speeds, accelerations and forces: Jᵀ·F, the inverse-dynamics residual (with its Coriolis
// and gyroscopic terms), blocks of the mass matrix and frame and station Jacobians. On the demo's 12-DoF knee
// leg (made in code) and on DM.osim (shared data: 6-DoF knee and patellofemoral joints, custom
// joints with spline couplings).
#include "myoknee/model/tree_dynamics.h"

#include "myoknee/demo/demo_knee.h"
#include "myoknee/io/osim.h"
#include "myoknee/model/model.h"

#include "figures.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <random>

using namespace myoknee;

namespace {

using SimTK::SpatialVec;
using SimTK::Vec3;

double maxAbs(const SimTK::Vector& v) {
  double m = 0;
  for (int i = 0; i < v.size(); ++i) m = std::max(m, std::abs(v[i]));
  return m;
}

struct Errors {
  double jacobianTranspose = 0, residual = 0, massMatrix = 0, frameJacobian = 0, stationJacobian = 0;
};

/// Relative errors (max |ours − Simbody| / max |Simbody|) over `trials` random states.
Errors compareWithSimbody(const model::Model& model, int trials) {
  const auto& matter = model.matter();
  const int nu = model.defaultState().getNU(), nb = matter.getNumBodies();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uni(-1, 1);
  model::TreeWorkspace ws(matter, model.defaultState());
  Errors e;
  for (int t = 0; t < trials; ++t) {
    SimTK::State s = model.defaultState();
    for (int i = 0; i < s.getNQ(); ++i) s.updQ()[i] += 0.3 * uni(rng);
    for (int i = 0; i < nu; ++i) s.updU()[i] = 2 * uni(rng);
    matter.getSystem().realize(s, SimTK::Stage::Velocity);
    SimTK::Vector_<SpatialVec> F(nb);
    for (int b = 0; b < nb; ++b) F[b] = SpatialVec(Vec3(uni(rng), uni(rng), uni(rng)) * 10, Vec3(uni(rng), uni(rng), uni(rng)) * 100);
    SimTK::Vector mobility(nu), udot(nu);
    for (int i = 0; i < nu; ++i) mobility[i] = 10 * uni(rng), udot[i] = 5 * uni(rng);

    SimTK::Vector ref, ours;
    matter.multiplyBySystemJacobianTranspose(s, F, ref);
    model::multiplyByJacobianTranspose(matter, s, F, ws, ours);
    e.jacobianTranspose = std::max(e.jacobianTranspose, maxAbs(ours - ref) / maxAbs(ref));

    matter.calcResidualForceIgnoringConstraints(s, mobility, F, udot, ref);
    model::calcResidualForce(matter, s, mobility, F, udot, ws, ours);
    e.residual = std::max(e.residual, maxAbs(ours - ref) / maxAbs(ref));

    SimTK::Matrix M;
    matter.calcM(s, M);
    std::vector<int> all(static_cast<size_t>(nu));
    for (int i = 0; i < nu; ++i) all[static_cast<size_t>(i)] = i;
    std::vector<int> some = {nu - 1, 0, nu / 2};  // any order, any subset
    for (const auto& us : {all, some}) {
      const Eigen::Index n = static_cast<Eigen::Index>(us.size());
      Eigen::MatrixXd block(n, n);
      model::calcMassMatrixBlock(matter, s, us, ws, block);
      double d = 0, m = 0;
      for (Eigen::Index i = 0; i < n; ++i)
        for (Eigen::Index j = 0; j < n; ++j) {
          const double r = M(us[static_cast<size_t>(i)], us[static_cast<size_t>(j)]);
          d = std::max(d, std::abs(block(i, j) - r));
          m = std::max(m, std::abs(r));
        }
      e.massMatrix = std::max(e.massMatrix, d / m);
    }

    SimTK::Array_<SimTK::MobilizedBodyIndex> bodies = {SimTK::MobilizedBodyIndex(nb - 1), SimTK::MobilizedBodyIndex(nb / 2)};
    SimTK::Array_<Vec3> stations = {Vec3(0.01, -0.2, 0.03), Vec3(-0.05, 0.1, 0.02)};
    SimTK::Matrix_<SpatialVec> Jref, J(2, nu);
    matter.calcFrameJacobian(s, bodies, stations, Jref);
    for (int k = 0; k < 2; ++k) model::calcFrameJacobianRow(matter, s, bodies[static_cast<unsigned>(k)], stations[static_cast<unsigned>(k)], ws, k, J);
    double d = 0, m = 0;
    for (int k = 0; k < 2; ++k)
      for (int u = 0; u < nu; ++u)
        for (int h = 0; h < 2; ++h) {
          d = std::max(d, (J(k, u)[h] - Jref(k, u)[h]).norm());
          m = std::max(m, Jref(k, u)[h].norm());
        }
    e.frameJacobian = std::max(e.frameJacobian, d / m);

    SimTK::Matrix Sref, S(6, nu);
    matter.calcStationJacobian(s, bodies, stations, Sref);
    for (int k = 0; k < 2; ++k) model::calcStationJacobianRows(matter, s, bodies[static_cast<unsigned>(k)], stations[static_cast<unsigned>(k)], ws, 3 * k, S);
    d = 0, m = 0;
    for (int i = 0; i < 6; ++i)
      for (int u = 0; u < nu; ++u) d = std::max(d, std::abs(S(i, u) - Sref(i, u))), m = std::max(m, std::abs(Sref(i, u)));
    e.stationJacobian = std::max(e.stationJacobian, d / m);
  }
  std::printf("%d bodies, %d u, %d random states: relative error J^T F %.2e, residual %.2e, M %.2e, frame J %.2e, station J %.2e\n",
              nb, nu, trials, e.jacobianTranspose, e.residual, e.massMatrix, e.frameJacobian, e.stationJacobian);
  return e;
}

/// Every operator equals Simbody's to round-off (the largest seen: 6.0e-16).
void expectRoundOff(const Errors& e) {
  EXPECT_LT(e.jacobianTranspose, 4e-15);
  EXPECT_LT(e.residual, 4e-15);
  EXPECT_LT(e.massMatrix, 4e-15);
  EXPECT_LT(e.frameJacobian, 4e-15);
  EXPECT_LT(e.stationJacobian, 4e-15);
}

}  // namespace

TEST(TreeDynamics, MatchesSimbodyOnTheDemoKneeLeg) {
  const auto model = model::compile(demo::makeDemoKneeLegSpec());
  const Errors e = compareWithSimbody(*model, 20);
  expectRoundOff(e);
}

TEST(TreeDynamics, MatchesSimbodyOnDM) {
  MYOKNEE_REQUIRE_DATA("dm/DM.osim");
  const auto model = model::compile(io::readOsim(test::dataPath("dm/DM.osim")));
  const Errors e = compareWithSimbody(*model, 20);
  expectRoundOff(e);
}
