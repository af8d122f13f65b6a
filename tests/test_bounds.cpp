// The size of a run bounded before anything is allocated (bounds.h): frames of a step over a
// range, the smallest step that fits, and the memory estimate.
#include "myoknee/bounds.h"

#include "myoknee/error.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using myoknee::boundedStepCount;
using myoknee::boundedStepTimes;

TEST(Bounds, StepCountIncludesBothEnds) {
  EXPECT_EQ(boundedStepCount(0, 90, 5, "--step"), 19);
  EXPECT_EQ(boundedStepCount(0, 0.03, 0.01, "--step"), 4);  // round-off of 0.03 / 0.01 kept
  EXPECT_EQ(boundedStepCount(1, 1, 0.5, "--step"), 1);
  const std::vector<double> t = boundedStepTimes(0, 0.03, 0.01, "--step");
  ASSERT_EQ(t.size(), 4u);
  EXPECT_EQ(t.back(), 0.03);
}

TEST(Bounds, StepsPastTheLimitNameTheOptionAndWhatFits) {
  // passive-flexion --step 1e-9 over 0–90 deg: 9e10 frames (Eigen was asked for a negative size).
  myoknee::test::expectInputError([] { boundedStepCount(0, 90, 1e-9, "--step"); },
                                  {"--step 1e-09: 9e+10 frames from 0 to 90", "more than the 2000000 a run takes", "a step of at least 4.5e-05"});
  myoknee::test::expectInputError([] { boundedStepTimes(0, 1.6, 1e-9, "--step (or time_step)"); }, {"--step (or time_step) 1e-09", "1.6e+09 frames"});
  myoknee::test::expectInputError([] { boundedStepCount(0, 1, 0, "--step"); }, {"--step 0: expected a finite step > 0"});
  myoknee::test::expectInputError([] { boundedStepCount(0, 1, -1, "--step"); }, {"expected a finite step > 0"});
  myoknee::test::expectInputError([] { boundedStepCount(0, 1, std::nan(""), "--step"); }, {"expected a finite step > 0"});
  myoknee::test::expectInputError([] { boundedStepCount(0, std::numeric_limits<double>::infinity(), 1, "--end"); }, {"not finite"});
  myoknee::test::expectInputError([] { boundedStepCount(2, 1, 0.1, "--start/--end"); }, {"runs backwards"});
  EXPECT_EQ(boundedStepCount(0, 1, 1e-6, "--step"), 1000001);
  EXPECT_EQ(boundedStepCount(0, 1, 1.0 / (myoknee::kMaxRunFrames - 1), "--step"), myoknee::kMaxRunFrames);
}

TEST(Bounds, MemoryPastHalfTheMachineIsRefused) {
  myoknee::requireRunMemory(1e6, 1e3, "comak");  // 1 GB
  myoknee::test::expectInputError([] { myoknee::requireRunMemory(1e9, 1e6, "comak"); }, {"comak: 1e+09 frames would need about", "GB, more than half"});
}
