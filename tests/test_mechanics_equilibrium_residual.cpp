// Equilibrium residual and its Jacobian on DM at a frame of dm-bouncy's IK: the Newton Jacobian
// (analytic contact stiffness through the relative frame Jacobians + forward differences of the
// non-contact part) against central differences of the full residual; and the residual is the
// negative of inverse dynamics when contact and muscles are off.
#include "myoknee/mechanics/equilibrium_residual.h"

#include "myoknee/io/osim.h"
#include "myoknee/io/table.h"
#include "myoknee/mechanics/kinematics.h"
#include "figures.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

using namespace myoknee;

namespace {

struct DmFrame {
  std::unique_ptr<const model::Model> model;
  std::unique_ptr<model::Data> data;
};

DmFrame dmAtFrame(int frame) {
  DmFrame f;
  f.model = model::compile(io::readOsim(test::dataPath("dm/DM.osim")));
  f.data = std::make_unique<model::Data>(*f.model);
  const io::Table ik = io::readSto(test::dataPath("dm-bouncy/trial/DM_bouncy1_1_IK.mot"));
  const Eigen::MatrixXd Q = mechanics::coordinatesFromTable(*f.model, ik);
  f.data->q = Q.row(frame).transpose();
  mechanics::applyCouplers(*f.model, f.data->q);
  f.data->qdot.setZero();
  f.data->qddot.setZero();
  return f;
}

}  // namespace

TEST(EquilibriumResidual, NewtonJacobianMatchesCentralDifferencesOnDM) {
  MYOKNEE_REQUIRE_DATA("dm/DM.osim");
  MYOKNEE_REQUIRE_DATA("dm-bouncy/trial/DM_bouncy1_1_IK.mot");
  DmFrame f = dmAtFrame(48);
  const model::Model& m = *f.model;
  model::Data& d = *f.data;
  mechanics::ResidualWorkspace ws(m, mechanics::defaultKneeSecondaryCoordinates(m));
  ASSERT_EQ(ws.secondary.size(), 11u);
  mechanics::EquilibriumLoads loads;
  loads.defaultActivation = 0.01;
  const mechanics::ResidualOptions ro;
  const Eigen::Index n = 11;
  Eigen::VectorXd r(n), rp(n), rm(n);
  Eigen::MatrixXd J(n, n), Jfd(n, n);
  mechanics::calcEquilibriumJacobian(m, d, loads, ro, ws, r, J);
  for (int k = 0; k < 2; ++k)
    std::printf("DM frame 48 pair %s: |F| %.1f N, %d contacting triangles\n", m.contacts()[k].parameters.name.c_str(),
                d.contacts[k].total.force.norm(), d.contacts[k].total.numContacting);
  for (Eigen::Index i = 0; i < n; ++i) {
    const int c = ws.secondary[static_cast<size_t>(i)].value;
    const double h = ws.translational[static_cast<size_t>(i)] ? 1e-7 : 1e-6;
    const double q = d.q[c];
    d.q[c] = q + h;
    mechanics::calcEquilibriumResidual(m, d, loads, ro, ws, rp);
    d.q[c] = q - h;
    mechanics::calcEquilibriumResidual(m, d, loads, ro, ws, rm);
    d.q[c] = q;
    Jfd.col(i) = (rp - rm) / (2 * h);
  }
  double worst = 0, best = 1;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double rel = (J.col(i) - Jfd.col(i)).norm() / Jfd.col(i).norm();
    worst = std::max(worst, rel);
    best = std::min(best, rel);
    std::printf("  column %-10s |dr/dq| %.4g, relative error of the Newton Jacobian %.2e\n",
                m.coordinate(ws.secondary[static_cast<size_t>(i)]).name.c_str(), Jfd.col(i).norm(), rel);
  }
  const double whole = (J - Jfd).norm() / Jfd.norm();
  std::printf("DM Newton Jacobian vs central differences: worst column %.2e, whole matrix %.2e\n", worst, whole);
  MYOKNEE_FIGURE("best_column", best);
  MYOKNEE_FIGURE("worst_column", worst);
  MYOKNEE_FIGURE("whole_matrix", whole);
  MYOKNEE_FIGURE("pf_contact_force", d.contacts[1].total.force.norm());
  MYOKNEE_FIGURE("pf_contact_triangles", d.contacts[1].total.numContacting);
  // Achieved: whole matrix 2.3e-6, columns 1.5e-7 – 3.8e-5 (the central differences' own error).
  EXPECT_LT(whole, 5e-6);
  EXPECT_LT(worst, 1e-4);
  EXPECT_GT(d.contacts[1].total.force.norm(), 1e4);  // a heavily loaded frame: the contact term matters
}

TEST(EquilibriumResidual, WithoutContactAndMusclesItIsMinusInverseDynamics) {
  MYOKNEE_REQUIRE_DATA("dm/DM.osim");
  MYOKNEE_REQUIRE_DATA("dm-bouncy/trial/DM_bouncy1_1_IK.mot");
  DmFrame f = dmAtFrame(30);
  const model::Model& m = *f.model;
  model::Data& d = *f.data;
  mechanics::ResidualWorkspace ws(m, mechanics::defaultKneeSecondaryCoordinates(m));
  mechanics::ResidualOptions ro;
  ro.contact = false;
  ro.muscles = false;
  Eigen::VectorXd r(11);
  mechanics::calcEquilibriumResidual(m, d, {}, ro, ws, r);
  mechanics::InverseDynamicsOptions noContact;
  noContact.contacts = false;
  mechanics::calcInverseDynamics(m, d, {}, noContact);
  double worstOff = 0;
  for (Eigen::Index i = 0; i < 11; ++i) worstOff = std::max(worstOff, std::abs(r[i] + d.tau[ws.secondary[static_cast<size_t>(i)].value]));
  std::printf("residual without contact and muscles vs −(inverse dynamics): %.3g\n", worstOff);
  MYOKNEE_FIGURE("without_contact", worstOff);
  EXPECT_LT(worstOff, 1e-11);
  // With contact, the residual equals minus inverse dynamics with contact (both at the same poses).
  ro.contact = true;
  mechanics::calcEquilibriumResidual(m, d, {}, ro, ws, r);
  mechanics::calcInverseDynamics(m, d, {});
  double worst = 0;
  for (Eigen::Index i = 0; i < 11; ++i) worst = std::max(worst, std::abs(r[i] + d.tau[ws.secondary[static_cast<size_t>(i)].value]));
  std::printf("residual with contact vs −(inverse dynamics with contact): %.3g\n", worst);
  MYOKNEE_FIGURE("with_contact", worst);
  EXPECT_LT(worst, 2e-11);  // achieved 3.6e-12
}
