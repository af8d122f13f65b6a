// The side of a model's knee (model/knee_side.h): flags, names, and a model's 12-DoF knee found
// from its free knee coordinates — DM's right, a left 12-DoF spec, GC5's 1-DoF knees none, two
// 12-DoF knees ambiguous.
#include "myoknee/model/knee_side.h"

#include "myoknee/io/osim.h"
#include "myoknee/model/model.h"
#include "myoknee/model/spec.h"
#include "shared_data.h"

#include <gtest/gtest.h>

using namespace myoknee;
using namespace myoknee::model;

TEST(KneeSide, FlagsAndNames) {
  EXPECT_EQ(parseKneeSide("Left"), KneeSide::Left);
  EXPECT_EQ(parseKneeSide("l"), KneeSide::Left);
  EXPECT_EQ(parseKneeSide("RIGHT"), KneeSide::Right);
  EXPECT_EQ(parseKneeSide("r"), KneeSide::Right);
  test::expectInputError([] { parseKneeSide("up", "--side"); }, {"--side", "up", "left or right"});
  EXPECT_EQ(onSide("knee_flex", KneeSide::Left), "knee_flex_l");
  EXPECT_EQ(std::string(sideSuffix(KneeSide::Right)), "r");
  EXPECT_EQ(sideOfName("walker_knee_l"), KneeSide::Left);
  EXPECT_EQ(sideOfName("tibia_r"), KneeSide::Right);
  EXPECT_FALSE(sideOfName("pelvis").has_value());
  EXPECT_EQ(comakDefaultPrimary(KneeSide::Left),
            (std::vector<std::string>{"hip_flex_l", "hip_add_l", "hip_rot_l", "knee_flex_l", "ankle_flex_l"}));
  Coordinate c;
  c.joint = "pf_l";
  c.name = "pf_tx_l";
  EXPECT_TRUE(isKneeSecondaryCoordinate(c, KneeSide::Left));
  EXPECT_FALSE(isKneeSecondaryCoordinate(c, KneeSide::Right));
  c.joint = "knee_l";
  c.name = "knee_flex_l";
  EXPECT_FALSE(isKneeSecondaryCoordinate(c, KneeSide::Left));
}

TEST(KneeSide, TheModelsTwelveDofKnee) {
  MYOKNEE_REQUIRE_DATA("dm/DM.osim");
  MYOKNEE_REQUIRE_DATA("ps/models/GC5.osim");
  // DM: a 12-DoF right knee; its left knee is 1-DoF (pf_l's coordinates follow knee_flex_l by couplers).
  const ModelSpec dm = io::readOsim(test::dataPath("dm/DM.osim"));
  EXPECT_EQ(findTwelveDofKneeSide(dm), KneeSide::Right);
  const auto compiled = compile(dm, CompileOptions::withoutContact());
  EXPECT_EQ(twelveDofKneeSide(*compiled), KneeSide::Right);
  EXPECT_EQ(resolveKneeSide(*compiled, "left"), KneeSide::Left);  // a flag wins
  // GC5: walker knees, no 12-DoF knee.
  const ModelSpec gc5 = io::readOsim(test::dataPath("ps/models/GC5.osim"));
  EXPECT_FALSE(findTwelveDofKneeSide(gc5).has_value());
  const auto gc5Model = compile(gc5, CompileOptions::withoutContact());
  test::expectInputError([&] { twelveDofKneeSide(*gc5Model); }, {"GC5.osim", "a 12-DoF knee", "knee_l and pf_l"});
  // DM's right knee renamed to the left one's names: left; with a free secondary coordinate on
  // both knees: ambiguous.
  ModelSpec left = dm;
  for (auto& c : left.coordinates)
    if (c.joint == "knee_r") c.joint = "knee_x", c.name += "_x";  // out of the way
  for (auto& c : left.coordinates)
    if (c.joint == "knee_l" && c.name == "knee_flex_l") {
      CoordinateSpec add = c;
      add.name = "knee_add_l";
      left.coordinates.push_back(add);
      break;
    }
  EXPECT_EQ(findTwelveDofKneeSide(left), KneeSide::Left);
  ModelSpec both = left;
  for (auto& c : both.coordinates)
    if (c.joint == "knee_x") c.joint = "knee_r";
  test::expectInputError([&] { findTwelveDofKneeSide(both); }, {"DM.osim", "both knee_l and knee_r", "--side"});
}
