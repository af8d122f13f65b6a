// Marker trajectories (myoknee/marker_table.h), the core type below the .trc reader: markers by
// name and a frame's position of one.
#include "myoknee/marker_table.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace myoknee;

TEST(MarkerTable, MarkersByNameAndPositionsByFrame) {
  MarkerTable t;
  t.markers = {"RASI", "LASI", "RKNE"};
  t.time = {0.0, 0.01};
  t.xyz.resize(2, 9);
  for (Eigen::Index f = 0; f < 2; ++f)
    for (Eigen::Index k = 0; k < 9; ++k) t.xyz(f, k) = 10.0 * static_cast<double>(f) + static_cast<double>(k);
  t.xyz.block<1, 3>(1, 3).setConstant(std::numeric_limits<double>::quiet_NaN());  // LASI missing in frame 1
  EXPECT_EQ(t.marker("RASI"), 0);
  EXPECT_EQ(t.marker("RKNE"), 2);
  EXPECT_EQ(t.marker("rkne"), -1);  // names are case-sensitive, as in the .trc
  EXPECT_EQ(t.position(0, 2), Eigen::Vector3d(6, 7, 8));
  EXPECT_EQ(t.position(1, 0), Eigen::Vector3d(10, 11, 12));
  EXPECT_TRUE(std::isnan(t.position(1, 1).x()));
}
