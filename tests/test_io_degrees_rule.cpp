// The degrees rule of a coordinates file (io/degrees_rule.h): the header key, OpenSim 3.x's
// header line, OpenSim 4's default, and which coordinates each rule converts.
#include "myoknee/io/degrees_rule.h"

#include "myoknee/error.h"

#include <gtest/gtest.h>

using namespace myoknee;

TEST(DegreesRule, FromTheHeaderKeyOrOpenSim3sLine) {
  io::Table t;
  EXPECT_EQ(io::degreesRule(t), io::DegreesRule::OpenSim4);
  t.comments = {"Units are S.I. units (second, meters, Newtons, ...)", "Angles are in degrees."};
  EXPECT_EQ(io::degreesRule(t), io::DegreesRule::OpenSim3);
  io::markOpenSim4DegreesRule(t);
  EXPECT_EQ(io::degreesRule(t), io::DegreesRule::OpenSim4);
  EXPECT_EQ(t.header.at("coordinateDegreesRule"), "OpenSim4");
  for (const auto& c : t.comments) EXPECT_EQ(c.find('='), std::string::npos) << "a comment with '=' would read as a key: " << c;
  t.header["coordinateDegreesRule"] = "OpenSim3";
  EXPECT_EQ(io::degreesRule(t), io::DegreesRule::OpenSim3);
  t.header["coordinateDegreesRule"] = "radians";
  t.source = "q.mot";
  EXPECT_THROW(io::degreesRule(t), InputError);
}

TEST(DegreesRule, CoupledCoordinatesAreConvertedOnlyUnderOpenSim3) {
  using model::MotionType;
  EXPECT_TRUE(io::inDegreesUnder(io::DegreesRule::OpenSim3, MotionType::Rotational, MotionType::Coupled));
  EXPECT_FALSE(io::inDegreesUnder(io::DegreesRule::OpenSim4, MotionType::Rotational, MotionType::Coupled));
  EXPECT_TRUE(io::inDegreesUnder(io::DegreesRule::OpenSim4, MotionType::Rotational, MotionType::Rotational));
  EXPECT_FALSE(io::inDegreesUnder(io::DegreesRule::OpenSim3, MotionType::Translational, MotionType::Translational));
}
