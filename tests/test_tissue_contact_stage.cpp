// The contact stage on the real implant meshes: DM (knee_contact, pf_contact) and
// P1_lenhart2015 (tf_contact_Med, tf_contact_Lat, pf_contact) at dm-bouncy's IK kinematics.
// Analytic stiffness against central differences; forces over the trial (muscles off: contact
// only, at the given kinematics); wrenches on both bodies balance; a missing mesh is an InputError.
#include "myoknee/tissue/contact_stage.h"

#include "myoknee/io/osim.h"
#include "myoknee/io/table.h"
#include "myoknee/mechanics/kinematics.h"

#include "contact_fixtures.h"
#include "figures.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

using namespace myoknee;
using namespace myoknee::tissue;
using myoknee::model::buildContactMesh;
using myoknee::model::ContactMesh;
using myoknee::model::ContactMeshProperties;
using myoknee::model::kRegionLateral;
using myoknee::model::kRegionMedial;

namespace {

const char* kIK = "dm-bouncy/trial/DM_bouncy1_1_IK.mot";

struct Loaded {
  std::unique_ptr<const model::Model> model;
  Eigen::MatrixXd Q;
  std::vector<double> time;
};

Loaded load(const std::string& osim) {
  Loaded l;
  l.model = model::compile(io::readOsim(test::dataPath(osim)));
  const io::Table ik = io::readSto(test::dataPath(kIK));
  l.Q = mechanics::coordinatesFromTable(*l.model, ik);
  l.time = ik.time;
  return l;
}

void setFrame(const Loaded& l, model::Data& data, Eigen::Index row) {
  data.q = l.Q.row(row).transpose();
  mechanics::calcPositionKinematics(*l.model, data);
}

/// (moment, force) of the triangles in `keep` only.
Vector6d keptWrench(const ContactMesh& cm, const ContactPairState& s, const std::vector<char>& keep) {
  Vector6d w = Vector6d::Zero();
  for (int i = 0; i < cm.numTriangles(); ++i) {
    if (!keep[i] || !(s.pressure[i] > 0)) continue;
    const Eigen::Vector3d f = -s.pressure[i] * cm.areas[i] * cm.normals[i];
    w.head<3>() += cm.centers[i].cross(f);
    w.tail<3>() += f;
  }
  return w;
}

/// The analytic stiffness of the triangles in `keep`: Σ (dp/dd)·A·[c × (−n); −n]·(∂d/∂δ)ᵀ.
Matrix6d keptStiffness(const ContactMesh& cm, const ContactPairState& s, const std::vector<char>& keep) {
  Matrix6d K = Matrix6d::Zero();
  for (int i = 0; i < cm.numTriangles(); ++i) {
    if (!keep[i] || !(s.pressureSlope[i] > 0)) continue;
    Vector6d w;
    w << -cm.centers[i].cross(cm.normals[i]), -cm.normals[i];
    K += s.pressureSlope[i] * cm.areas[i] * w * s.depthGradient[i].transpose();
  }
  return K;
}

/// For each pair: the largest FD error of the stiffness over `rows` where the pair is in contact.
/// The stiffness asserted is the library's: data.contacts[k].stiffness after calcContacts with
/// stiffness on. It equals the sum of its triangles' terms (re-assembled here) to round-off; the
/// analytic stiffness holds the hit triangles fixed, and a ray that leaves the edge of the target
/// mesh (or jumps to another surface) within the ±h stencil makes the force itself jump, so such
/// triangles are counted, reported and left out of both sides of the comparison; at frames where
/// none switches, the library's whole stiffness is compared with the differences directly.
/// `bound` is the asserted FD error (near the worst achieved over the model's pairs).
void checkStiffness(const Loaded& l, const std::vector<Eigen::Index>& rows, double bound) {
  model::Data data(*l.model);
  for (int k = 0; k < static_cast<int>(l.model->contacts().size()); ++k) {
    const model::Contact& c = l.model->contacts()[k];
    const ContactMesh& cm = l.model->contactMeshes()[c.castingMesh].mesh;
    const ContactMesh& tm = l.model->contactMeshes()[c.targetMesh].mesh;
    double worst = 0, worstAll = 0, worstNoSwitch = 0, worstAssembly = 0;
    int checked = 0, switchMin = 1 << 30, switchMax = 0, trianglesMin = 1 << 30, trianglesMax = 0, framesNoSwitch = 0;
    for (Eigen::Index row : rows) {
      setFrame(l, data, row);
      ContactOptions withK;
      withK.stiffness = true;
      calcContacts(*l.model, data, withK);
      const ContactPairState& base = data.contacts[k];
      if (base.total.numContacting == 0) continue;
      ContactPairState scratch(cm);
      std::vector<char> keep(cm.numTriangles(), 1);
      // The library's stiffness is the sum of its triangles' terms.
      const double assembly = test::relativeStiffnessError(base.stiffness, keptStiffness(cm, base, keep));
      auto eval = [&](const Eigen::Isometry3d& X) {
        scratch.hitTriangle = base.hitTriangle;
        calcArticularContact(c.parameters, cm, tm, X, {}, scratch);
        for (int i = 0; i < cm.numTriangles(); ++i)
          if (scratch.hitTriangle[i] != base.hitTriangle[i]) keep[i] = 0;
        return keptWrench(cm, scratch, keep);
      };
      const double h = 1e-7;
      test::finiteDifferenceStiffness(data.contactX_TC[k], eval, h);  // marks the triangles that switch
      const Matrix6d Kfd = test::finiteDifferenceStiffness(data.contactX_TC[k], eval, h);
      const int left = static_cast<int>(std::count(keep.begin(), keep.end(), 0));
      const double errAll = test::relativeStiffnessError(base.stiffness, Kfd);
      const double err = test::relativeStiffnessError(keptStiffness(cm, base, keep), Kfd);
      std::printf("%s %s t = %.3f s: |F| = %.1f N, %d triangles (%d switch within ±h), stiffness FD error %.2e "
                  "(library's whole stiffness %.2e; it equals the sum of its triangles to %.1e)\n",
                  l.model->name().c_str(), c.parameters.name.c_str(), l.time[row], base.total.force.norm(),
                  base.total.numContacting, left, err, errAll, assembly);
      worst = std::max(worst, err);
      worstAll = std::max(worstAll, errAll);
      worstAssembly = std::max(worstAssembly, assembly);
      if (left == 0) worstNoSwitch = std::max(worstNoSwitch, errAll), ++framesNoSwitch;
      switchMin = std::min(switchMin, left), switchMax = std::max(switchMax, left);
      trianglesMin = std::min(trianglesMin, base.total.numContacting), trianglesMax = std::max(trianglesMax, base.total.numContacting);
      ++checked;
    }
    std::printf("%s %s: worst stiffness FD error %.2e over %d frames in contact (library's whole stiffness %.2e at the %d "
                "frames where no ray switches, %.2e with the switching rays); %d–%d of %d–%d triangles switch\n",
                l.model->name().c_str(), c.parameters.name.c_str(), worst, checked, worstNoSwitch, framesNoSwitch, worstAll,
                switchMin, switchMax, trianglesMin, trianglesMax);
    const std::string key = c.parameters.name;
    MYOKNEE_FIGURE(key + "_worst_fd_error", worst);
    MYOKNEE_FIGURE(key + "_switch_min", switchMin);
    MYOKNEE_FIGURE(key + "_switch_max", switchMax);
    MYOKNEE_FIGURE(key + "_triangles_min", trianglesMin);
    MYOKNEE_FIGURE(key + "_triangles_max", trianglesMax);
    MYOKNEE_FIGURE(key + "_error_with_switching", worstAll);
    EXPECT_GT(checked, 3) << key;
    EXPECT_LT(worst, bound) << key;
    EXPECT_LT(worstAssembly, 1e-13) << key;
    if (framesNoSwitch > 0) EXPECT_LT(worstNoSwitch, bound) << key;
  }
}

/// Total force of each pair over the trial: finite, and zero exactly when no triangle touches;
/// the range of |F| and the frames separated are recorded and asserted (`expected`: per pair the
/// lowest and highest |F| [N] and the frames separated).
struct TrialExpectation {
  double lo, hi;
  int separated;
};

void checkTrial(const Loaded& l, const std::vector<TrialExpectation>& expected) {
  model::Data data(*l.model);
  const int np = static_cast<int>(l.model->contacts().size());
  ASSERT_EQ(static_cast<int>(expected.size()), np);
  std::vector<double> lo(np, std::numeric_limits<double>::infinity()), hi(np, 0);
  std::vector<int> separated(np, 0);
  double worstBalance = 0;
  for (Eigen::Index row = 0; row < l.Q.rows(); ++row) {
    setFrame(l, data, row);
    calcContacts(*l.model, data);
    for (int k = 0; k < np; ++k) {
      const ContactSummary& s = data.contacts[k].total;
      const double f = s.force.norm();
      ASSERT_TRUE(std::isfinite(f)) << l.model->contacts()[k].parameters.name << " row " << row;
      EXPECT_EQ(f == 0, s.numContacting == 0);
      if (s.numContacting == 0) ++separated[k];
      lo[k] = std::min(lo[k], f);
      hi[k] = std::max(hi[k], f);
      // The forces on the two bodies balance: equal and opposite, and their moments about a
      // common point (ground origin) cancel.
      const auto& mC = l.model->contactMeshes()[l.model->contacts()[k].castingMesh];
      const auto& mT = l.model->contactMeshes()[l.model->contacts()[k].targetMesh];
      const SimTK::Vec3 oC = l.model->matter().getMobilizedBody(l.model->body(mC.body).mobod).getBodyOriginLocation(data.state);
      const SimTK::Vec3 oT = l.model->matter().getMobilizedBody(l.model->body(mT.body).mobod).getBodyOriginLocation(data.state);
      const SimTK::SpatialVec& wC = data.contactOnCasting_G[k];
      const SimTK::SpatialVec& wT = data.contactOnTarget_G[k];
      worstBalance = std::max({worstBalance, (wC[1] + wT[1]).norm() / (1 + f), (wC[0] + oC % wC[1] + wT[0] + oT % wT[1]).norm() / (1 + f)});
    }
  }
  for (int k = 0; k < np; ++k) {
    const std::string name = l.model->contacts()[k].parameters.name;
    std::printf("%s %s over %d frames: |F| from %.1f to %.1f N, separated in %d frames\n", l.model->name().c_str(), name.c_str(),
                static_cast<int>(l.Q.rows()), lo[k], hi[k], separated[k]);
    MYOKNEE_FIGURE(name + "_force_min", lo[k]);
    MYOKNEE_FIGURE(name + "_force_max", hi[k]);
    MYOKNEE_FIGURE(name + "_frames_separated", separated[k]);
    EXPECT_NEAR(lo[k], expected[k].lo, 0.001 * expected[k].hi + 0.05) << name;
    EXPECT_NEAR(hi[k], expected[k].hi, 0.001 * expected[k].hi) << name;
    EXPECT_EQ(separated[k], expected[k].separated) << name;
  }
  std::printf("%s: the wrenches on the two bodies balance to %.3g (relative to 1 + |F|)\n", l.model->name().c_str(), worstBalance);
  MYOKNEE_FIGURE("worst_balance", worstBalance);
  EXPECT_LT(worstBalance, 1e-14);  // 2e-16
}

}  // namespace

TEST(ContactStage, DMStiffnessMatchesCentralDifferences) {
  MYOKNEE_REQUIRE_DATA("dm/DM.osim");
  MYOKNEE_REQUIRE_DATA(kIK);
  const Loaded l = load("dm/DM.osim");
  ASSERT_EQ(l.model->contacts().size(), 2u);
  checkStiffness(l, {0, 24, 48, 72, 96}, 1e-8);  // worst 1.9e-9 (pf_contact), 2.3e-10 (knee_contact)
}

TEST(ContactStage, P1Lenhart2015StiffnessMatchesCentralDifferences) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/model/P1_lenhart2015.osim");
  const Loaded l = load("dm-bouncy/model/P1_lenhart2015.osim");
  ASSERT_EQ(l.model->contacts().size(), 3u);
  checkStiffness(l, {0, 24, 48, 72, 96}, 1.5e-9);  // worst 2.7e-10
}

TEST(ContactStage, DMForcesOverTheTrial) {
  MYOKNEE_REQUIRE_DATA("dm/DM.osim");
  MYOKNEE_REQUIRE_DATA(kIK);
  checkTrial(load("dm/DM.osim"), {{0.0, 492.5, 3}, {10223.8, 34422.9, 0}});
}

TEST(ContactStage, P1Lenhart2015ForcesOverTheTrial) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/model/P1_lenhart2015.osim");
  checkTrial(load("dm-bouncy/model/P1_lenhart2015.osim"), {{53.5, 73.2, 0}, {28.2, 39.4, 0}, {24.5, 43.3, 0}});
}

TEST(ContactStage, MissingContactMeshIsAnInputErrorUnlessSkipped) {
  MYOKNEE_REQUIRE_DATA("jam-walking/model/lenhart2015.osim");
  const model::ModelSpec spec = io::readOsim(test::dataPath("jam-walking/model/lenhart2015.osim"));
  test::expectInputError([&] { model::compile(spec); },
                         {"femur_cartilage", "lenhart2015-R-femur-cartilage.stl", "lenhart2015.osim", spec.name});
  const auto skipped = model::compile(spec, model::CompileOptions::withoutContact());
  EXPECT_TRUE(skipped->contacts().empty());
}

TEST(ContactStage, P1Lenhart2015EqualsOpenSim451ForceReporter) {
  // OpenSim 4.5.1's ForceReporter at the same prescribed, unfiltered kinematics (reference-opensim).
  const std::string refFile = "dm-bouncy/reference-opensim/analyze_raw/analyze_raw_ForceReporter_forces.sto";
  MYOKNEE_REQUIRE_DATA("dm-bouncy/model/P1_lenhart2015.osim");
  MYOKNEE_REQUIRE_DATA(refFile);
  const Loaded l = load("dm-bouncy/model/P1_lenhart2015.osim");
  const io::Table ref = io::readSto(test::dataPath(refFile));
  ASSERT_EQ(ref.rows(), l.Q.rows());
  model::Data data(*l.model);
  // Worst |ours − OpenSim| of the total force (N), moment (N·m), area (mm²), mean and max pressure
  // (kPa) and centre of pressure (mm, where in contact), over all frames and the three pairs.
  double force = 0, moment = 0, area = 0, pressure = 0, cop = 0, peak = 0;
  int frames = 0;
  for (Eigen::Index r = 0; r < ref.rows(); ++r) {
    ASSERT_NEAR(ref.time[r], l.time[r], 1e-9);
    setFrame(l, data, r);
    calcContacts(*l.model, data);
    for (size_t k = 0; k < l.model->contacts().size(); ++k) {
      const auto& c = l.model->contacts()[k];
      const std::string p = c.parameters.name + "." + l.model->contactMeshes()[c.castingMesh].mesh.name + ".total.";
      const ContactSummary& t = data.contacts[k].total;
      const auto col = [&](const std::string& q) { return ref.data(r, ref.requireColumn(p + q)); };
      for (int a = 0; a < 3; ++a) {
        const std::string x(1, "xyz"[a]);
        force = std::max(force, std::abs(t.force[a] - col("contact_force_" + x)));
        moment = std::max(moment, std::abs(t.moment[a] - col("contact_moment_" + x)));
        if (t.numContacting > 0) cop = std::max(cop, 1e3 * std::abs(t.centerOfPressure[a] - col("center_of_pressure_" + x)));
        peak = std::max(peak, std::abs(col("contact_force_" + x)));
      }
      area = std::max(area, 1e6 * std::abs(t.contactArea - col("contact_area")));
      pressure = std::max({pressure, 1e-3 * std::abs(t.meanPressure - col("mean_pressure")),
                           1e-3 * std::abs(t.maxPressure - col("max_pressure"))});
    }
    ++frames;
  }
  std::printf("P1 contact vs OpenSim 4.5.1 over %d frames, 3 pairs (peak component %.1f N): force %.3g N, moment %.3g N·m, "
              "area %.3g mm², pressure %.3g kPa, centre of pressure %.3g mm\n", frames, peak, force, moment, area, pressure, cop);
  MYOKNEE_FIGURE("worst_force_N", force);
  MYOKNEE_FIGURE("worst_moment_Nm", moment);
  MYOKNEE_FIGURE("worst_area_mm2", area);
  MYOKNEE_FIGURE("worst_pressure_kPa", pressure);
  MYOKNEE_FIGURE("worst_cop_mm", cop);
  EXPECT_GT(peak, 50);
  // Achieved: the reference's 10 significant digits (8e-9 N, 2e-10 N·m, 5e-5 mm², 2e-6 kPa, 5e-8 mm).
  EXPECT_LT(force, 1e-7);
  EXPECT_LT(moment, 1e-8);
  EXPECT_LT(area, 5e-4);
  EXPECT_LT(pressure, 2e-5);
  EXPECT_LT(cop, 5e-7);
}
