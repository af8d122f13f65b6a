// The contact resultants per insert compartment: a symmetric pair of condyles in a two-dish insert
// off the centre of its frame is split 50/50 (the frame's z half-spaces are not), one condyle alone
// loads only its compartment, and on DM's knee the two compartments make up the total.
#include "myoknee/tissue/contact_compartments.h"

#include "contact_fixtures.h"
#include "figures.h"
#include "myoknee/io/osim.h"
#include "myoknee/model/data.h"
#include "myoknee/model/model.h"
#include "myoknee/mechanics/kinematics.h"
#include "myoknee/tissue/articular_contact.h"
#include "myoknee/tissue/contact_stage.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace myoknee;
using namespace myoknee::model;

namespace {

constexpr double kMiddle = 0.02;  ///< the insert's middle, on +z of its frame
constexpr double kDish = 0.02;    ///< the dishes' centres either side of it

struct Pressed {
  tissue::ContactPairState state;
  std::array<ContactSummary, 2> split;
};

/// Spherical condyles (radius 30 mm) at `centres` (z), each 0.5 mm into the two-dish insert.
Pressed press(const ContactMesh& insert, std::initializer_list<double> centres) {
  ContactMeshProperties p;
  p.elasticModulus = 46.3e6;
  p.poissonsRatio = 0.46;
  const ContactMesh femur = buildContactMesh("condyles", test::condyles(0.03, 0.0005, centres), p);
  tissue::ContactPairParameters pair;
  pair.maxProximity = 0.01;
  Pressed out{tissue::ContactPairState(insert), {}};
  tissue::calcArticularContact(pair, insert, femur, Eigen::Isometry3d::Identity(), {}, out.state);
  tissue::calcCompartmentSummaries(insert, splitInsertCompartments(insert.centers, {0, 1, 0}, {0, 0, 1}), out.state, out.split);
  return out;
}

ContactMesh insertMesh() {
  ContactMeshProperties p;
  p.elasticModulus = 46.3e6;
  p.poissonsRatio = 0.46;
  return buildContactMesh("insert", test::twoDishInsert(kMiddle, kDish, 0.06), p);
}

}  // namespace

TEST(ContactCompartments, ASymmetricLoadIsSplitEvenly) {
  const ContactMesh insert = insertMesh();
  const Pressed s = press(insert, {kMiddle - kDish, kMiddle + kDish});
  const double medial = s.split[0].force.norm(), lateral = s.split[1].force.norm();
  ASSERT_GT(medial, 10.0);
  const double imbalance = std::abs(medial - lateral) / (medial + lateral);
  EXPECT_LT(MYOKNEE_FIGURE("compartment_imbalance", imbalance), 1e-14);
  EXPECT_NEAR(medial + lateral, s.state.total.force.norm(), 1e-12 * s.state.total.force.norm());
  EXPECT_EQ(s.split[0].numContacting + s.split[1].numContacting, s.state.total.numContacting);
  EXPECT_NEAR(s.split[0].centerOfPressure.z(), kMiddle + kDish, 1e-6);
  EXPECT_NEAR(s.split[1].centerOfPressure.z(), kMiddle - kDish, 1e-6);
  // The mesh frame's z half-spaces (JAM's regions 4 and 5) cut the lateral patch in half.
  const double minusZ = s.state.regional[kRegionMedial].force.norm(), plusZ = s.state.regional[kRegionLateral].force.norm();
  EXPECT_NEAR(MYOKNEE_FIGURE("frame_z_imbalance", std::abs(plusZ - minusZ) / (plusZ + minusZ)), 0.5, 0.005);
}

TEST(ContactCompartments, OneCondyleLoadsOnlyItsCompartment) {
  const ContactMesh insert = insertMesh();
  for (int side : {+1, -1}) {
    const Pressed s = press(insert, {kMiddle + side * kDish});
    const ContactSummary& loaded = s.split[side > 0 ? 0 : 1];
    const ContactSummary& unloaded = s.split[side > 0 ? 1 : 0];
    ASSERT_GT(loaded.force.norm(), 10.0);
    EXPECT_EQ(unloaded.numContacting, 0);
    EXPECT_EQ(unloaded.force.norm(), 0.0);
    EXPECT_TRUE(std::isnan(unloaded.centerOfPressure.x()));
    EXPECT_LT((loaded.force - s.state.total.force).norm(), 1e-12 * loaded.force.norm());
    EXPECT_LT((loaded.moment - s.state.total.moment).norm(), 1e-12 * loaded.moment.norm());
    EXPECT_EQ(loaded.contactArea, s.state.total.contactArea);
  }
}

TEST(ContactCompartments, DmsCompartmentsMakeUpTheTotal) {
  MYOKNEE_REQUIRE_DATA("dm/DM.osim");
  const auto dm = compile(io::readOsim(test::dataPath("dm/DM.osim")));
  int index = -1, pair = -1;
  for (size_t k = 0; k < dm->contactMeshes().size(); ++k)
    if (dm->contactMeshes()[k].mesh.name == "tibia_implant") index = static_cast<int>(k);
  for (size_t k = 0; k < dm->contacts().size(); ++k)
    if (dm->contacts()[k].castingMesh == index) pair = static_cast<int>(k);
  ASSERT_GE(pair, 0);
  const ContactMesh& insert = dm->contactMeshes()[static_cast<size_t>(index)].mesh;
  const InsertCompartments c = tibialInsertCompartments(*dm, index);
  model::Data data(*dm);  // DM's default pose: its settled extension, in contact
  mechanics::calcPositionKinematics(*dm, data);
  tissue::calcContacts(*dm, data);
  std::array<ContactSummary, 2> split;
  tissue::calcCompartmentSummaries(insert, c, data.contacts[static_cast<size_t>(pair)], split);
  const ContactSummary& total = data.contacts[static_cast<size_t>(pair)].total;
  ASSERT_GT(total.force.norm(), 1.0);
  EXPECT_LT((split[0].force + split[1].force - total.force).norm(), 1e-12 * total.force.norm());
  EXPECT_EQ(split[0].numContacting + split[1].numContacting, total.numContacting);
  // Both condyles bear load at extension, each centre of pressure on its own side of the split.
  // At DM's default pose (its coordinates' default values, not an equilibrium) only the lateral
  // condyle touches, 10 mm and more to the lateral side of the split; the frame of DM's insert is
  // turned π about the tibia's y, so its region 4 (mesh −z) is the lateral side, here the same
  // triangles.
  const ContactSummary& frameMinusZ = data.contacts[static_cast<size_t>(pair)].regional[kRegionMedial];
  EXPECT_EQ(split[0].numContacting, 0);
  EXPECT_EQ(split[1].numContacting, frameMinusZ.numContacting);
  EXPECT_LT((split[1].force - frameMinusZ.force).norm(), 1e-12 * total.force.norm());
  EXPECT_LT((split[1].centerOfPressure - c.planePoint).dot(c.planeNormal), -0.01);
  EXPECT_NEAR(MYOKNEE_FIGURE("lateral_force_at_default_pose_n", split[1].force.norm()), 9211.6, 0.5);
}
