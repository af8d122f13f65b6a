// Blankevoort ligaments on P1_lenhart2015's 76 (wrapped) bundles: only stretched bundles pull, and
// the generalized forces of the bundles on straight or cylinder-wrapped paths do no net work around
// a closed loop of knee motion (they are the gradient of the stored energy; damping is off at zero
// speed); those on ellipsoids are measured.
#include "myoknee/io/osim.h"
#include "myoknee/io/table.h"
#include "myoknee/mechanics/kinematics.h"
#include "myoknee/model/data.h"
#include "myoknee/muscle/path.h"
#include "myoknee/tissue/blankevoort_ligament.h"
#include "figures.h"
#include "shared_data.h"
#include "myoknee/signal/opensim_filter.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace myoknee;

namespace {

bool wrapsAnEllipsoid(const model::Model& model, const model::Ligament& l) {
  for (const auto& w : l.path.wraps)
    if (model.wrapObjects()[w.object].kind == muscle::WrapObject::Kind::Ellipsoid) return true;
  return false;
}

/// Σ of the energies of the chosen bundles at data.q, and their generalized forces Σ F r (r the
/// virtual-work moment arms of the path, as inverse dynamics applies them; zero speed, so no damping).
double ligamentEnergyAndForces(const model::Model& model, model::Data& data, bool ellipsoidWrapped, Eigen::VectorXd& Q) {
  double U = 0;
  Q.setZero(model.numCoordinates());
  Eigen::VectorXd r(model.numCoordinates());
  for (const auto& l : model.ligaments()) {
    if (wrapsAnEllipsoid(model, l) != ellipsoidWrapped) continue;
    muscle::calcPathState(model, data, l.path, false, data.pathState);
    U += tissue::calcBlankevoortEnergy(l.parameters, data.pathState.length);
    muscle::calcMomentArms(model, data, l.path, data.pathState, r);
    Q += tissue::calcBlankevoortForce(l.parameters, data.pathState.length, 0).total * r;
  }
  return U;
}

}  // namespace

TEST(LigamentsOnModel, OnlyStretchedBundlesPullAndTheLoopDoesNoWork) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/model/P1_lenhart2015.osim");
  const auto model = model::compile(io::readOsim(test::dataPath("dm-bouncy/model/P1_lenhart2015.osim")),
                                    model::CompileOptions::withoutContact());
  const Eigen::MatrixXd Q = mechanics::coordinatesFromTable(*model, io::readSto(test::dataPath("dm-bouncy/trial/DM_bouncy1_1_IK.mot")));
  model::Data data(*model);

  // Slack bundles carry no force, stretched ones do (at every 8th IK frame).
  int slack = 0, taut = 0;
  for (Eigen::Index f = 0; f < Q.rows(); f += 8) {
    data.q = Q.row(f).transpose();
    mechanics::applyCouplers(*model, data.q);
    mechanics::calcPositionKinematics(*model, data);
    for (const auto& l : model->ligaments()) {
      muscle::calcPathState(*model, data, l.path, false, data.pathState);
      const double F = tissue::calcBlankevoortForce(l.parameters, data.pathState.length, 0).total;
      if (data.pathState.length <= l.parameters.slackLength) {
        ++slack;
        EXPECT_EQ(F, 0) << l.name;
      } else {
        ++taut;
        EXPECT_GT(F, 0) << l.name;
      }
    }
  }
  std::printf("76 bundles at 13 IK frames: %d slack (no force), %d stretched (pulling)\n", slack, taut);
  MYOKNEE_FIGURE("slack", slack);
  MYOKNEE_FIGURE("stretched", taut);
  EXPECT_EQ(slack, 768);
  EXPECT_EQ(taut, 220);

  // A closed loop in (knee_flex_r, knee_rot_r, knee_tx_r) around IK frame 40: the work of the
  // ligament forces, ∫ Q·dq (midpoint rule), against the drop of the stored energy at every point
  // and around the loop. Bundles on straight or cylinder-wrapped paths are conservative; on
  // OpenSim's ellipsoid wrap the plane is not the length-stationary one, so their virtual-work
  // forces are not exactly the energy's gradient (reported).
  const int flex = model->findCoordinate("knee_flex_r")->value, rot = model->findCoordinate("knee_rot_r")->value;
  const int tx = model->findCoordinate("knee_tx_r")->value;
  const Eigen::VectorXd q0 = Q.row(40).transpose();
  auto pose = [&](double s) {
    Eigen::VectorXd q = q0;
    q[flex] += 0.35 * (1 - std::cos(2 * M_PI * s));
    q[rot] += 0.08 * std::sin(2 * M_PI * s);
    q[tx] += 0.002 * std::sin(4 * M_PI * s);
    mechanics::applyCouplers(*model, q);
    return q;
  };
  int counts[2] = {0, 0};
  for (const auto& l : model->ligaments()) ++counts[wrapsAnEllipsoid(*model, l) ? 1 : 0];
  struct Loop {
    double work = 0, worst = 0, U0 = 0, Umax = 0;
  };
  auto runLoop = [&](bool ellipsoid, int n) {
    Loop L;
    Eigen::VectorXd Qlig;
    for (int i = 0; i <= n; ++i) {
      data.q = pose(double(i) / n);
      mechanics::calcPositionKinematics(*model, data);
      const double U = ligamentEnergyAndForces(*model, data, ellipsoid, Qlig);
      if (i == 0) L.U0 = U;
      L.Umax = std::max(L.Umax, U);
      L.worst = std::max(L.worst, std::abs(L.work + (U - L.U0)));
      if (i == n) break;
      data.q = pose((i + 0.5) / n);
      mechanics::calcPositionKinematics(*model, data);
      ligamentEnergyAndForces(*model, data, ellipsoid, Qlig);
      L.work += Qlig.dot(pose(double(i + 1) / n) - pose(double(i) / n));
    }
    std::printf("closed loop (knee_flex_r +0…40°, knee_rot_r ±4.6°, knee_tx_r ±2 mm; %d steps), %d bundles %s: energy "
                "%.4f J at the start, up to %.3f J; net work %.3g J; worst |W(s) + ΔU(s)| %.3g J\n", n, counts[ellipsoid],
                ellipsoid ? "with an ellipsoid wrap" : "straight or cylinder-wrapped", L.U0, L.Umax, L.work, L.worst);
    return L;
  };
  // Conservative bundles: what is left is the midpoint rule's error, which falls as h² (4× per
  // halving), and its Richardson extrapolation (4 W_2n − W_n)/3 vanishes.
  const Loop coarse = runLoop(false, 1000), fine = runLoop(false, 2000);
  const double extrapolated = (4 * fine.work - coarse.work) / 3;
  std::printf("  straight/cylinder bundles: error ratio 1000 → 2000 steps %.2f (work), %.2f (worst); extrapolated net work %.3g J\n",
              coarse.work / fine.work, coarse.worst / fine.worst, extrapolated);
  MYOKNEE_FIGURE("bundles_conservative", counts[0]);
  MYOKNEE_FIGURE("bundles_ellipsoid", counts[1]);
  MYOKNEE_FIGURE("net_work", fine.work);
  MYOKNEE_FIGURE("worst_work_plus_energy_change", fine.worst);
  MYOKNEE_FIGURE("energy_max", fine.Umax);
  MYOKNEE_FIGURE("work_ratio", coarse.work / fine.work);
  MYOKNEE_FIGURE("worst_ratio", coarse.worst / fine.worst);
  MYOKNEE_FIGURE("extrapolated_net_work", extrapolated);
  // The midpoint rule's h²: 3.97× and 3.99× per halving; the extrapolation leaves 2.7e-9 J.
  EXPECT_GT(std::abs(coarse.work), 3.9 * std::abs(fine.work));
  EXPECT_GT(coarse.worst, 3.9 * fine.worst);
  EXPECT_LT(std::abs(extrapolated), 1e-8);
  // Ellipsoid-wrapped: not exactly conservative (0.039 J of net work, 2e-4 of the energy).
  const Loop ell = runLoop(true, 2000);
  MYOKNEE_FIGURE("ellipsoid_net_work", ell.work);
  MYOKNEE_FIGURE("ellipsoid_energy_max", ell.Umax);
  MYOKNEE_FIGURE("ellipsoid_work_over_energy", ell.work / ell.Umax);
  EXPECT_NEAR(ell.work, 0.039, 0.005);
}


TEST(LigamentsOnModel, P1Lenhart2015EqualsOpenSim451ForceReporter) {
  // OpenSim 4.5.1's ForceReporter at the same prescribed, unfiltered kinematics (reference-opensim),
  // speeds from quintic GCV splines of the coordinates as its AnalyzeTool computes them.
  const std::string refFile = "dm-bouncy/reference-opensim/analyze_raw/analyze_raw_ForceReporter_forces.sto";
  MYOKNEE_REQUIRE_DATA("dm-bouncy/model/P1_lenhart2015.osim");
  MYOKNEE_REQUIRE_DATA(refFile);
  const auto model = model::compile(io::readOsim(test::dataPath("dm-bouncy/model/P1_lenhart2015.osim")),
                                    model::CompileOptions::withoutContact());
  const io::Table ik = io::readSto(test::dataPath("dm-bouncy/trial/DM_bouncy1_1_IK.mot"));
  const io::Table ref = io::readSto(test::dataPath(refFile));
  const Eigen::MatrixXd Q = mechanics::coordinatesFromTable(*model, ik);
  const signal::SplinedKinematics k = signal::splineKinematicsLikeOpenSim(ik.time, Q, -1, ik.time);
  model::Data data(*model);
  // Three kinds of path: straight (exact), one cylinder wrap (OpenSim 4.5 skips the tangency
  // adjustment of a path's only wrap without a visualizer: its path is never shorter than ours),
  // ellipsoid wraps (OpenSim's chords and iterated tangents: never longer than ours).
  enum Kind { Straight, SingleCylinder, Ellipsoid };
  const char* kindName[] = {"straight", "single cylinder", "ellipsoid"};
  struct Worst { double lengthMin = 0, lengthMax = 0, force = 0; std::string forceName; int count = 0; };
  Worst worst[3];
  for (size_t l = 0; l < model->ligaments().size(); ++l) {
    const auto& lig = model->ligaments()[l];
    Kind kind = Straight;
    for (const auto& w : lig.path.wraps) {
      const auto wk = model->wrapObjects()[static_cast<size_t>(w.object)].kind;
      if (wk == muscle::WrapObject::Kind::Ellipsoid) kind = Ellipsoid;
      else if (wk == muscle::WrapObject::Kind::Cylinder && lig.path.wraps.size() == 1 && kind == Straight) kind = SingleCylinder;
    }
    const int lengthCol = ref.requireColumn(lig.name + ".length"), forceCol = ref.requireColumn(lig.name + ".force_total");
    Worst& w = worst[kind];
    ++w.count;
    double dMin = 0, dMax = 0, dF = 0;
    for (Eigen::Index f = 0; f < ref.rows(); ++f) {
      data.q = k.q.row(f).transpose();
      data.qdot = k.qdot.row(f).transpose();
      mechanics::calcVelocityKinematics(*model, data);
      muscle::calcPathState(*model, data, lig.path, true, data.pathState);
      const auto F = tissue::calcBlankevoortForce(lig.parameters, data.pathState.length, data.pathState.lengtheningSpeed);
      const double d = data.pathState.length - ref.data(f, lengthCol);
      dMin = std::min(dMin, d);
      dMax = std::max(dMax, d);
      dF = std::max(dF, std::abs(F.total - ref.data(f, forceCol)));
    }
    w.lengthMin = std::min(w.lengthMin, dMin);
    w.lengthMax = std::max(w.lengthMax, dMax);
    if (dF > w.force) w.force = dF, w.forceName = lig.name;
    if (kind == Straight) {
      EXPECT_LT(std::max(-dMin, dMax), 2e-10) << lig.name;
      EXPECT_LT(dF, 1e-8) << lig.name;
    } else if (kind == SingleCylinder) {
      EXPECT_GT(dMin, -7e-5) << lig.name;
      EXPECT_LT(dMax, 1e-9) << lig.name;
      EXPECT_LT(dF, 0.12) << lig.name;
    } else {
      // OpenSim's chords make its path shorter; its tangent iteration stops a few 1e-8 m early.
      EXPECT_GT(dMin, -5e-8) << lig.name;
      EXPECT_LT(dMax, 6e-6) << lig.name;
      EXPECT_LT(dF, 0.08) << lig.name;
    }
  }
  for (int kind = 0; kind < 3; ++kind) {
    const Worst& w = worst[kind];
    std::printf("%-16s %2d ligaments: length ours − OpenSim %.3g … %.3g m, worst force %.3g N (%s)\n", kindName[kind], w.count,
                w.lengthMin, w.lengthMax, w.force, w.forceName.c_str());
  }
  MYOKNEE_FIGURE("straight_count", worst[Straight].count);
  MYOKNEE_FIGURE("straight_length_m", std::max(-worst[Straight].lengthMin, worst[Straight].lengthMax));
  MYOKNEE_FIGURE("straight_force_N", worst[Straight].force);
  MYOKNEE_FIGURE("single_cylinder_count", worst[SingleCylinder].count);
  MYOKNEE_FIGURE("single_cylinder_length_shortfall_m", -worst[SingleCylinder].lengthMin);
  MYOKNEE_FIGURE("single_cylinder_force_N", worst[SingleCylinder].force);
  MYOKNEE_FIGURE("ellipsoid_count", worst[Ellipsoid].count);
  MYOKNEE_FIGURE("ellipsoid_length_excess_m", worst[Ellipsoid].lengthMax);
  MYOKNEE_FIGURE("ellipsoid_length_shortfall_m", -worst[Ellipsoid].lengthMin);
  MYOKNEE_FIGURE("ellipsoid_force_N", worst[Ellipsoid].force);
}
