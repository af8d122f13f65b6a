// The compartments of a tibial insert follow its geometry: a synthetic two-dish insert off the
// centre of its frame is split at its own middle, and DM's insert is split between its condylar
// tracks, on its intercondylar eminence.
#include "myoknee/model/insert_compartments.h"

#include "contact_fixtures.h"
#include "figures.h"
#include "myoknee/io/osim.h"
#include "myoknee/model/model.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace myoknee;
using namespace myoknee::model;

namespace {

constexpr double kMiddle = 0.02;  ///< the insert's middle sits this far along +z of its frame
constexpr double kDish = 0.02;    ///< the dwell points are this far either side of the middle

}  // namespace

TEST(InsertCompartments, ATwoDishInsertOffTheFrameCentreIsSplitAtItsOwnMiddle) {
  const ContactMesh insert = buildContactMesh("insert", test::twoDishInsert(kMiddle, kDish, 0.06), {});
  const InsertCompartments c = splitInsertCompartments(insert.centers, {0, 1, 0}, {0, 0, 1});
  ASSERT_TRUE(c.found);
  // The dwells: the dishes' lowest points, to a fraction of the 0.5 mm grid.
  EXPECT_NEAR(c.medialDwell.z(), kMiddle + kDish, 1e-4);
  EXPECT_NEAR(c.lateralDwell.z(), kMiddle - kDish, 1e-4);
  EXPECT_NEAR(c.medialDwell.x(), 0, 1e-4);
  EXPECT_NEAR(c.planePoint.z(), kMiddle, 1e-12);
  EXPECT_NEAR(c.planeNormal.z(), 1.0, 1e-12);
  int wrong = 0, byFrameZ = 0;
  for (int i = 0; i < insert.numTriangles(); ++i) {
    const bool medial = insert.centers[i].z() > kMiddle;
    wrong += (c.compartment[i] == kMedialCompartment) != medial ? 1 : 0;
    byFrameZ += (insert.centers[i].z() > 0) != medial ? 1 : 0;
  }
  EXPECT_EQ(wrong, 0);
  EXPECT_EQ(byFrameZ, insert.numTriangles() / 4);  // the frame's own z = 0 would misplace a quarter
}

TEST(InsertCompartments, TheSplitTurnsWithTheInsert) {
  // The same insert turned 20° about its up axis and moved: the split is the same set of triangles.
  const ContactMesh insert = buildContactMesh("insert", test::twoDishInsert(kMiddle, kDish, 0.06), {});
  const Eigen::Matrix3d R = Eigen::AngleAxisd(20 * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector3d t(0.003, -0.01, 0.007);
  std::vector<Eigen::Vector3d> moved;
  for (const auto& c : insert.centers) moved.push_back(R * c + t);
  // `medial` given only roughly (the tibia's z, 20° off the insert's own medial axis).
  const InsertCompartments a = splitInsertCompartments(insert.centers, {0, 1, 0}, {0, 0, 1});
  const InsertCompartments b = splitInsertCompartments(moved, {0, 1, 0}, {0, 0, 1});
  ASSERT_TRUE(a.found && b.found);
  EXPECT_EQ(a.compartment, b.compartment);
  // The dwells to a micrometre: round-off may move a triangle across the edge of a dwell's band.
  EXPECT_LT((b.medialDwell - (R * a.medialDwell + t)).norm(), 1e-6);
  EXPECT_LT((b.lateralDwell - (R * a.lateralDwell + t)).norm(), 1e-6);
  EXPECT_LT((b.planeNormal - R * a.planeNormal).norm(), 1e-4);
}

TEST(InsertCompartments, NothingToSplitIsNotFound) {
  EXPECT_FALSE(splitInsertCompartments({{0, 0, 0}}, {0, 1, 0}, {0, 0, 1}).found);  // one side empty
  EXPECT_FALSE(splitInsertCompartments({{0, 0, 0.01}, {0, 0, -0.01}}, {0, 1, 0}, {0, 1, 0}).found);  // medial ∥ up
  const InsertCompartments none = splitInsertCompartments({}, {0, 1, 0}, {0, 0, 1});
  EXPECT_FALSE(none.found);
  EXPECT_TRUE(none.compartment.empty());
}

TEST(InsertCompartments, DmsInsertIsSplitBetweenItsCondylarTracks) {
  MYOKNEE_REQUIRE_DATA("dm/DM.osim");
  const auto dm = compile(io::readOsim(test::dataPath("dm/DM.osim")));
  int index = -1;
  for (size_t k = 0; k < dm->contactMeshes().size(); ++k)
    if (dm->contactMeshes()[k].mesh.name == "tibia_implant") index = static_cast<int>(k);
  ASSERT_GE(index, 0);
  const ContactMeshOnBody& tibia = dm->contactMeshes()[static_cast<size_t>(index)];
  const InsertCompartments c = tibialInsertCompartments(*dm, index);
  ASSERT_TRUE(c.found);
  // In the tibia's frame: the medial dwell on −z (a right knee), the lateral on +z. DM's tracks are
  // troughs nearly flat from 15 to 40 mm either side of the middle (0.1 mm of height), so each dwell
  // is the middle of its trough.
  const auto inTibia = [&](const Eigen::Vector3d& p) {
    const SimTK::Vec3 v = tibia.X_BM * SimTK::Vec3(p[0], p[1], p[2]);
    return Eigen::Vector3d(v[0], v[1], v[2]);
  };
  const Eigen::Vector3d m = inTibia(c.medialDwell), l = inTibia(c.lateralDwell);
  EXPECT_LT(m.z(), -0.02);
  EXPECT_GT(l.z(), 0.02);
  EXPECT_NEAR(MYOKNEE_FIGURE("dwell_separation_mm", 1e3 * (m - l).norm()), 56.76, 0.05);
  // The plane lies on the crest of the eminence between the tracks: the mean offset from the
  // plane of the triangles within 0.5 mm of the highest point less than 15 mm from it.
  const SimTK::Vec3 y = ~tibia.X_BM.R() * SimTK::Vec3(0, 1, 0);  // the tibia's long axis, in the mesh frame
  const Eigen::Vector3d up(y[0], y[1], y[2]);
  double top = -std::numeric_limits<double>::infinity();
  for (const auto& x : tibia.mesh.centers)
    if (std::abs((x - c.planePoint).dot(c.planeNormal)) < 0.015) top = std::max(top, x.dot(up));
  double sum = 0;
  int n = 0;
  for (const auto& x : tibia.mesh.centers)
    if (std::abs((x - c.planePoint).dot(c.planeNormal)) < 0.015 && x.dot(up) > top - 5e-4) sum += (x - c.planePoint).dot(c.planeNormal), ++n;
  ASSERT_GT(n, 10);
  const double crest = MYOKNEE_FIGURE("crest_offset_from_split_mm", 1e3 * sum / n);
  EXPECT_NEAR(crest, 1.33, 0.01);  // the crest is 1.3 mm to the medial side of the dwells' midpoint
  const double offset = MYOKNEE_FIGURE("split_offset_from_frame_z_mm", 1e3 * c.planePoint.dot(c.planeNormal));
  EXPECT_NEAR(offset, -0.41, 0.01);
  // No other mesh of DM is an insert.
  for (size_t k = 0; k < dm->contactMeshes().size(); ++k)
    if (static_cast<int>(k) != index) EXPECT_FALSE(tibialInsertCompartments(*dm, static_cast<int>(k)).found) << dm->contactMeshes()[k].mesh.name;
}
