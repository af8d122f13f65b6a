// The knee graft: DM's knee grafted onto DM's own femur and tibia reproduces DM; a left graft of
// the right template mirrors its ligament lengths; PS's implant registers onto DM's design; bad
// inputs are refused.
#include "myoknee/mechanics/knee_graft.h"

#include "figures.h"
#include "myoknee/demo/demo_model.h"
#include "myoknee/io/mesh.h"
#include "myoknee/io/osim.h"
#include "myoknee/mechanics/passive_flexion.h"
#include "myoknee/model/data.h"
#include "myoknee/model/frame_resolver.h"
#include "myoknee/model/mesh_patch.h"
#include "myoknee/model/realize.h"
#include "myoknee/muscle/path.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace myoknee;
using mechanics::GraftImplant;
using mechanics::KneeGraftOptions;
using model::ModelSpec;

namespace {

// The template's own contact mesh as a subject implant, at its frame's pose (mirrored for the
// other side: vertices M·v in the mesh's own frame, pose M·R·M and M·p).
GraftImplant implantOf(const ModelSpec& spec, const std::string& mesh, bool mirror) {
  const model::FrameResolver frames(spec);
  for (const auto& m : spec.contactMeshes) {
    if (m.name != mesh) continue;
    const model::ResolvedFrame f = frames.resolve(m.frame, "test");
    const SimTK::Transform X = f.X_BF * SimTK::Transform(model::bodyFixedXYZ(m.orientation), SimTK::Vec3(m.translation[0], m.translation[1], m.translation[2]));
    Eigen::Matrix3d R;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) R(i, j) = X.R()[i][j];
    Eigen::Vector3d p(X.p()[0], X.p()[1], X.p()[2]);
    GraftImplant g;
    g.mesh = *m.mesh;
    g.file = m.meshFile;
    if (mirror) {
      g.mesh = model::mapMesh(g.mesh, model::sagittalMirror(), Eigen::Vector3d::Zero());
      R = model::mirrorRotation(R);
      p.z() = -p.z();
    }
    g.translation = p;
    g.orientation = model::bodyFixedXYZFromRotation(R);
    return g;
  }
  ADD_FAILURE() << "no contact mesh " << mesh;
  return {};
}

KneeGraftOptions dmOptions(const ModelSpec& dm, const std::string& side) {
  KneeGraftOptions o;
  o.side = side;
  const bool mirror = side == "l";
  o.femoralComponent = implantOf(dm, "femur_implant", mirror);
  o.tibialInsert = implantOf(dm, "tibia_implant", mirror);
  return o;
}

// Every ligament's length at the model's default pose with `set` coordinates overriding.
std::map<std::string, double> ligamentLengths(const ModelSpec& spec, const std::map<std::string, double>& set) {
  const auto model = model::compile(spec, model::CompileOptions::withoutContact());
  model::Data data(*model);
  for (const auto& [name, v] : set) data.q[model->requireCoordinate(name, "test").value] = v;
  model::applyCouplers(*model, data.q);
  model::calcPositionKinematics(*model, data);
  std::map<std::string, double> out;
  for (const auto& l : model->ligaments()) {
    muscle::calcPathState(*model, data, l.path, false, data.pathState);
    out[l.name] = data.pathState.length;
  }
  return out;
}

// Random knee poses: the 12 knee coordinates of `side` around the defaults of `spec`.
std::vector<std::map<std::string, double>> randomKneePoses(const ModelSpec& spec, const std::string& side, int n) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> flex(0, 1.6), rot(-0.05, 0.05), shift(-0.002, 0.002);
  std::vector<std::map<std::string, double>> out(1);
  for (int k = 0; k < n; ++k) {
    std::map<std::string, double> q;
    for (const auto& c : spec.coordinates) {
      if (c.joint != "knee_r" && c.joint != "pf_r") continue;
      const bool rotation = c.name.find("_t") == std::string::npos;
      q[mechanics::sideName(c.name, "r", side)] = c.name == "knee_flex_r" ? flex(rng) : c.defaultValue + (rotation ? rot(rng) : shift(rng));
    }
    out.push_back(q);
  }
  return out;
}

const model::CoordinateSpec& coordinate(const ModelSpec& spec, const std::string& name) {
  for (const auto& c : spec.coordinates)
    if (c.name == name) return c;
  ADD_FAILURE() << "no coordinate " << name;
  return spec.coordinates.front();
}

}  // namespace

TEST(KneeGraft, SideNames) {
  EXPECT_EQ(mechanics::sideName("knee_flex_r", "r", "l"), "knee_flex_l");
  EXPECT_EQ(mechanics::sideName("femur_r_offset", "r", "l"), "femur_l_offset");
  EXPECT_EQ(mechanics::sideName("MCLd1", "r", "l"), "MCLd1");
  EXPECT_EQ(mechanics::sideName("pf_flex_r", "r", "r"), "pf_flex_r");
  EXPECT_EQ(mechanics::normaliseSide("Left"), "l");
  EXPECT_EQ(mechanics::normaliseSide("r"), "r");
  test::expectInputError([] { mechanics::normaliseSide("up"); }, {"--side", "left or right"});
}

TEST(KneeGraft, FindsDmsKneeAndRefusesAModelWithout) {
  MYOKNEE_REQUIRE_DATA("dm/DM.osim");
  MYOKNEE_REQUIRE_DATA("ps/models/GC5.osim");
  const ModelSpec dm = io::readOsim(test::dataPath("dm/DM.osim"));
  const mechanics::TwelveDofKnee k = mechanics::findTwelveDofKnee(dm, "");
  EXPECT_EQ(k.side, "r");
  EXPECT_EQ(dm.joints[k.tibiofemoralJoint].name, "knee_r");
  EXPECT_EQ(dm.joints[k.patellofemoralJoint].name, "pf_r");
  EXPECT_EQ(k.patella, "patella_r");
  EXPECT_EQ(k.flexion, "knee_flex_r");
  EXPECT_EQ(dm.contacts[k.tibiofemoralContact].name, "knee_contact");
  EXPECT_EQ(dm.contacts[k.patellofemoralContact].name, "pf_contact");
  const ModelSpec gc5 = io::readOsim(test::dataPath("ps/models/GC5.osim"));
  test::expectInputError([&] { mechanics::findTwelveDofKnee(gc5, ""); }, {"GC5.osim", "12-DoF knee"});
  test::expectInputError([&] { mechanics::findTwelveDofKnee(dm, "left"); }, {"DM.osim", "side 'l'"});
}

TEST(KneeGraft, DmOntoItselfReproducesLigamentLengthsSlackLengthsAndDefaults) {
  MYOKNEE_REQUIRE_DATA("dm/DM.osim");
  const ModelSpec dm = io::readOsim(test::dataPath("dm/DM.osim"));
  const mechanics::KneeGraft g = mechanics::graftKnee(dm, dm, dmOptions(dm, "r"));
  const ModelSpec& s = g.spec.model;
  // The registration is the identity.
  for (const auto* b : {&g.report.femur, &g.report.tibia}) {
    EXPECT_TRUE(b->icp.converged);
    const double e = std::max({std::abs(b->transform.scale - 1), (b->transform.R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(),
                               b->transform.t.cwiseAbs().maxCoeff()});
    EXPECT_LT(MYOKNEE_FIGURE(b->templateBody + "_registration_error", e), 1e-14);
  }
  // Same elements, same defaults and slack lengths.
  ASSERT_EQ(s.ligaments.size(), dm.ligaments.size());
  ASSERT_EQ(s.coordinates.size(), dm.coordinates.size());
  double slack = 0, defaults = 0;
  for (size_t i = 0; i < dm.ligaments.size(); ++i) {
    EXPECT_EQ(s.ligaments[i].name, dm.ligaments[i].name);
    slack = std::max(slack, std::abs(s.ligaments[i].slackLength - dm.ligaments[i].slackLength));
  }
  for (size_t i = 0; i < dm.coordinates.size(); ++i) {
    EXPECT_EQ(s.coordinates[i].name, dm.coordinates[i].name);
    defaults = std::max(defaults, std::abs(s.coordinates[i].defaultValue - dm.coordinates[i].defaultValue));
  }
  EXPECT_LT(MYOKNEE_FIGURE("max_slack_difference_m", slack), 5e-15);
  EXPECT_LT(MYOKNEE_FIGURE("max_default_difference", defaults), 5e-15);
  // Ligament lengths at the default and at 20 random knee poses.
  double lengths = 0;
  for (const auto& q : randomKneePoses(dm, "r", 20)) {
    const auto a = ligamentLengths(dm, q), b = ligamentLengths(s, q);
    for (const auto& [name, l] : a) lengths = std::max(lengths, std::abs(b.at(name) - l));
  }
  EXPECT_LT(MYOKNEE_FIGURE("max_length_difference_m", lengths), 5e-15);
  // The re-attached quadriceps keep their tendon slack lengths.
  EXPECT_EQ(g.spec.reattachedMuscles.size(), 4u);
  for (const auto& m : g.spec.reattachedMuscles) EXPECT_LT(std::abs(m.newTendonSlackLength - m.oldTendonSlackLength), 1e-15) << m.name;
  // The contact meshes are DM's (the femoral one selected whole, the insert projected in place).
  ASSERT_EQ(s.contactMeshes.size(), 3u);
  for (size_t k = 0; k < 3; ++k) EXPECT_EQ(s.contactMeshes[k].mesh->triangles.size(), dm.contactMeshes[k].mesh->triangles.size());
}

TEST(KneeGraft, DmOntoItselfReproducesPassiveFlexion) {
  MYOKNEE_REQUIRE_DATA("dm/DM.osim");
  const ModelSpec dm = io::readOsim(test::dataPath("dm/DM.osim"));
  const mechanics::KneeGraft g = mechanics::graftKnee(dm, dm, dmOptions(dm, "r"));
  mechanics::PassiveFlexionOptions o;
  o.end = 90;
  o.step = 15;
  const auto run = [&](const ModelSpec& spec) {
    const auto model = model::compile(spec);
    model::Data data(*model);
    return mechanics::runPassiveFlexion(*model, data, o);
  };
  const auto a = run(dm), b = run(g.spec.model);
  ASSERT_TRUE(a.allConverged());
  ASSERT_TRUE(b.allConverged());
  const double kin = (a.secondaryValues - b.secondaryValues).cwiseAbs().maxCoeff();
  const double lig = (a.ligamentForces - b.ligamentForces).cwiseAbs().maxCoeff();
  const double con = (a.contactForces - b.contactForces).cwiseAbs().maxCoeff();
  EXPECT_LT(MYOKNEE_FIGURE("max_secondary_difference", kin), 1e-11);
  EXPECT_LT(MYOKNEE_FIGURE("max_ligament_force_difference_n", lig), 2e-10);
  EXPECT_LT(MYOKNEE_FIGURE("max_contact_force_difference_n", con), 2e-9);
}

TEST(KneeGraft, ALeftGraftOfTheRightTemplateMirrorsLigamentLengths) {
  MYOKNEE_REQUIRE_DATA("dm/DM.osim");
  const ModelSpec dm = io::readOsim(test::dataPath("dm/DM.osim"));
  const mechanics::KneeGraft g = mechanics::graftKnee(dm, dm, dmOptions(dm, "l"));
  const ModelSpec& s = g.spec.model;
  for (const auto* b : {&g.report.femur, &g.report.tibia})
    EXPECT_LT((b->transform.R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() + std::abs(b->transform.scale - 1) + b->transform.t.norm(), 1e-14);
  // Coordinates knee_flex_l … pf_tz_l with the template's defaults; the mirrored axes.
  for (const auto& c : dm.coordinates) {
    if (c.joint != "knee_r" && c.joint != "pf_r") continue;
    EXPECT_NEAR(coordinate(s, mechanics::sideName(c.name, "r", "l")).defaultValue, c.defaultValue, 1e-14) << c.name;
  }
  // The same lengths at the same coordinate values, on the right knee and the grafted left.
  double worst = 0;
  size_t compared = 0;
  for (const auto& ql : randomKneePoses(dm, "l", 20)) {
    std::map<std::string, double> qr;
    for (const auto& [n, v] : ql) qr[mechanics::sideName(n, "l", "r")] = v;
    const auto right = ligamentLengths(dm, qr), left = ligamentLengths(s, ql);
    for (const auto& l : dm.ligaments) {
      const std::string n = l.name == "ITB_r" ? "ITB_l" : l.name + "_l";
      worst = std::max(worst, std::abs(left.at(n) - right.at(l.name)));
      ++compared;
    }
  }
  EXPECT_EQ(compared, 21u * 149u);
  EXPECT_LT(MYOKNEE_FIGURE("max_length_difference_m", worst), 5e-15);
  // Slack lengths as the template's; the insert's triangles still face the femur (+y).
  for (const auto& l : s.ligaments)
    if (l.name.size() > 2 && l.name.substr(l.name.size() - 2) == "_l" && l.name != "ITB_l") {
      const std::string base = l.name.substr(0, l.name.size() - 2);
      for (const auto& t : dm.ligaments)
        if (t.name == base) EXPECT_NEAR(l.slackLength, t.slackLength, 1e-16) << l.name;
    }
  const model::ContactMeshSpec* insert = nullptr;
  for (const auto& m : s.contactMeshes)
    if (m.name == "tibia_implant_l") insert = &m;
  ASSERT_TRUE(insert);
  int up = 0;
  for (const auto& t : insert->mesh->triangles) {
    const Eigen::Vector3d n = (insert->mesh->vertices[t[1]] - insert->mesh->vertices[t[0]]).cross(insert->mesh->vertices[t[2]] - insert->mesh->vertices[t[0]]);
    up += n.y() > 0 ? 1 : 0;  // the insert's articular side is +y of its frame
  }
  EXPECT_GT(up, 0.9 * insert->mesh->triangles.size());
}

TEST(KneeGraft, RefusesBadInputs) {
  MYOKNEE_REQUIRE_DATA("dm/DM.osim");
  MYOKNEE_REQUIRE_DATA("ps/models/GC5.osim");
  const ModelSpec dm = io::readOsim(test::dataPath("dm/DM.osim"));
  const ModelSpec gc5 = io::readOsim(test::dataPath("ps/models/GC5.osim"));
  // A template without a 12-DoF knee.
  test::expectInputError([&] { mechanics::graftKnee(gc5, dm, dmOptions(dm, "r")); }, {"GC5.osim", "12-DoF knee"});
  // A side the target lacks: the demo leg is a right leg.
  const ModelSpec demo = demo::makeDemoLegSpec();
  test::expectInputError([&] { mechanics::graftKnee(dm, demo, dmOptions(dm, "l")); }, {"femur_l", "left knee"});
  // No implant meshes.
  KneeGraftOptions none;
  none.side = "r";
  test::expectInputError([&] { mechanics::graftKnee(dm, dm, none); }, {"femoral component and a tibial insert"});
  // A template contact mesh whose file was not found.
  ModelSpec missing = dm;
  missing.contactMeshes[0].mesh.reset();
  missing.contactMeshes[0].meshFound = false;
  test::expectInputError([&] { mechanics::graftKnee(missing, dm, dmOptions(dm, "r")); }, {"DM.osim", "contact mesh femur_implant", "not found"});
}

TEST(KneeGraft, PsImplantRegistersOntoDmsDesignAndCarriesTheQuadriceps) {
  MYOKNEE_REQUIRE_DATA("dm/DM.osim");
  MYOKNEE_REQUIRE_DATA("ps/models/GC5.osim");
  MYOKNEE_REQUIRE_DATA("ps/implant/stl/Femoral_Component.stl");
  const ModelSpec dm = io::readOsim(test::dataPath("dm/DM.osim"));
  const ModelSpec gc5 = io::readOsim(test::dataPath("ps/models/GC5.osim"));
  // PS's CAD in mm, placed as scripts/make_gc5_12dof places it (ps/implant/README.md §5, option B).
  const auto implant = [](const std::string& file, const Eigen::Vector3d& t, const Eigen::Vector3d& r) {
    GraftImplant g;
    g.mesh = model::mapMesh(io::readMesh(test::dataPath(file)), 1e-3 * Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
    g.translation = t;
    g.orientation = r;
    g.file = file;
    return g;
  };
  KneeGraftOptions o;
  o.side = "left";
  o.femoralComponent = implant("ps/implant/stl/Femoral_Component.stl", {-0.005474, -0.408061, 0.000164}, {0.013524, -0.009517, 0.004915});
  o.tibialInsert = implant("ps/implant/stl/Tibial_Insert.stl", {-0.005447, -0.042512, -0.000689}, {-0.010398, -0.009408, 0.011102});
  const mechanics::KneeGraft g = mechanics::graftKnee(dm, gc5, o);
  const auto& f = g.report.femur;
  const auto& t = g.report.tibia;
  // PS's component is DM's design at 1.051× (ps/implant/README.md); the insert is DM's insert.
  EXPECT_NEAR(MYOKNEE_FIGURE("femur_scale", f.transform.scale), 1.0507, 2e-4);
  EXPECT_NEAR(MYOKNEE_FIGURE("femur_mean_distance_mm", 1e3 * f.icp.meanDistance), 0.181, 0.01);
  EXPECT_NEAR(MYOKNEE_FIGURE("femur_max_distance_mm", 1e3 * f.icp.maxDistance), 1.72, 0.05);
  EXPECT_NEAR(MYOKNEE_FIGURE("femur_rotation_deg", model::rotationAngle(f.transform.R) * 180 / M_PI), 1.88, 0.02);
  EXPECT_NEAR(MYOKNEE_FIGURE("tibia_scale", t.transform.scale), 1.0003, 2e-4);
  EXPECT_NEAR(MYOKNEE_FIGURE("tibia_mean_distance_mm", 1e3 * t.icp.meanDistance), 0.005, 0.002);
  EXPECT_NEAR(MYOKNEE_FIGURE("tibia_max_distance_mm", 1e3 * t.icp.maxDistance), 0.149, 0.01);
  EXPECT_NEAR(MYOKNEE_FIGURE("tibia_rotation_deg", model::rotationAngle(t.transform.R) * 180 / M_PI), 5.27, 0.02);
  EXPECT_TRUE(f.icp.converged && t.icp.converged);
  MYOKNEE_FIGURE("femur_shaft_template_mm", 1e3 * f.templateLength);
  EXPECT_NEAR(MYOKNEE_FIGURE("femur_shaft_target_mm", 1e3 * f.targetLength), 418.3, 0.1);
  EXPECT_NEAR(MYOKNEE_FIGURE("pose_fit_rms_mm", 1e3 * g.report.poseFitRms), 0.486, 0.01);
  // Contact surfaces: PS's own femoral faces; DM's insert patch on PS's insert.
  ASSERT_EQ(g.report.patches.size(), 3u);
  EXPECT_EQ(g.report.patches[0].how, "subject faces");
  EXPECT_NEAR(MYOKNEE_FIGURE("femoral_patch_area_mm2", 1e6 * g.report.patches[0].area), 9577, 20);
  EXPECT_EQ(g.report.patches[1].how, "template projected");
  EXPECT_NEAR(MYOKNEE_FIGURE("insert_projection_max_mm", 1e3 * g.report.patches[1].projectionMax), 0.141, 0.01);
  // Slack lengths: DM's reference strains at the mapped geometry.
  double lo = 1e9, hi = 0;
  for (size_t i = 0; i < g.report.ligaments.size(); ++i) {
    lo = std::min(lo, g.report.graftSlack[i] / g.report.templateSlack[i]);
    hi = std::max(hi, g.report.graftSlack[i] / g.report.templateSlack[i]);
  }
  EXPECT_EQ(g.report.ligaments.size(), 149u);
  EXPECT_NEAR(MYOKNEE_FIGURE("slack_ratio_min", lo), 0.985, 0.002);
  EXPECT_NEAR(MYOKNEE_FIGURE("slack_ratio_max", hi), 1.063, 0.002);
  // The four quadriceps end on the grafted patella; their tendons lose what the path lost.
  ASSERT_EQ(g.spec.reattachedMuscles.size(), 4u);
  for (const auto& m : g.spec.reattachedMuscles) {
    EXPECT_NEAR(m.oldTendonSlackLength - m.newTendonSlackLength, m.oldLength - m.newLength, 1e-15);
    if (m.name == "recfem_l") EXPECT_NEAR(MYOKNEE_FIGURE("recfem_l_tendon_slack_m", m.newTendonSlackLength), 0.3715, 2e-4);
    for (const auto& mu : g.spec.model.muscles)
      if (mu.name == m.name) EXPECT_EQ(mu.path.points.back().frame, "patella_l");
  }
  // The grafted insert's triangles face the femur (+y of the insert's frame) after the mirror.
  for (const auto& cm : g.spec.model.contactMeshes)
    if (cm.name == "tibia_implant") {
      int up = 0;
      for (const auto& tri : cm.mesh->triangles)
        up += (cm.mesh->vertices[tri[1]] - cm.mesh->vertices[tri[0]]).cross(cm.mesh->vertices[tri[2]] - cm.mesh->vertices[tri[0]]).y() > 0;
      EXPECT_GT(up, 0.95 * cm.mesh->triangles.size());
    }
}
