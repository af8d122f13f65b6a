// COMAK's retries (ComakSettings::retryProximalFactors) on the demo leg's 12-DoF knee, made in code
// (no data files): a frame that one attempt leaves unconverged is solved again from the same start
// with another proximal weight, and the frames one attempt converges are not touched.
#include "myoknee/demo/demo_knee.h"
#include "myoknee/demo/demo_model.h"
#include "myoknee/mechanics/external_loads.h"
#include "myoknee/mechanics/trial.h"
#include "myoknee/model/model.h"
#include "myoknee/solve/comak.h"

#include "figures.h"

#include <gtest/gtest.h>

using namespace myoknee;

TEST(Comak, RetriesWithAnotherProximalWeightConvergeWhereOneAttemptDoesNot) {
  model::ModelSpec legSpec = demo::makeDemoLegSpec();
  demo::addDemoMuscles(legSpec);
  const auto leg = model::compile(legSpec);
  const demo::DemoTrial walk = demo::makeDemoTrial(*leg, 1.0, 100.0);
  const auto knee = model::compile(demo::makeDemoKneeLegSpec());
  const mechanics::ExternalLoadSet loads(*knee, walk.loads);
  // Terminal swing of the demo's walk (0.70–0.84 s) (the true kinematics, 6 Hz), where one attempt leaves frames
  // unconverged (line search failed or the iteration limit, at ü errors far below 1: a flat patella).
  mechanics::TrialSettings ts;
  ts.lowpassCutoff = 6;
  ts.inverseDynamics = ts.musclePaths = false;
  ts.startTime = 0.70;
  ts.endTime = 0.84;
  const mechanics::Trial trial = mechanics::prepareTrial(*knee, demo::withSecondaryColumns(*knee, walk.coordinates), &loads, nullptr, ts);
  solve::ComakSettings once = demo::demoKneeComakSettings(*knee);
  once.retryProximalFactors.clear();
  const solve::ComakSettings retried = demo::demoKneeComakSettings(*knee);
  ASSERT_EQ(retried.retryProximalFactors, (std::vector<double>{10, 0.1}));
  const solve::ComakResult a = solve::solveComak(*knee, trial, once);
  const solve::ComakResult b = solve::solveComak(*knee, trial, retried);
  const int frames = trial.frames();
  ASSERT_EQ(frames, 15);
  int firstFailure = -1, retriedFrames = 0;
  for (int f = 0; f < frames; ++f) {
    const auto& fa = a.frames[static_cast<size_t>(f)];
    const auto& fb = b.frames[static_cast<size_t>(f)];
    EXPECT_EQ(fa.attempts, 1);
    if (!fa.converged() && firstFailure < 0) firstFailure = f;
    EXPECT_TRUE(fb.converged()) << "t = " << fb.time << ": " << solve::toString(fb.status);
    EXPECT_LT(std::max(fb.maxPrimaryUdotError, fb.maxSecondaryUdotError), 1.0);
    if (fb.attempts > 1) {
      ++retriedFrames;
      EXPECT_GT(fb.iterations, 1);
    }
    std::printf("t = %.2f s: one attempt %s in %d iterations (ü %.2g); with retries %s, %d attempts, %d iterations\n", fa.time,
                solve::toString(fa.status), fa.iterations, std::max(fa.maxPrimaryUdotError, fa.maxSecondaryUdotError),
                solve::toString(fb.status), fb.attempts, fb.iterations);
  }
  MYOKNEE_FIGURE("unconverged_one_attempt", a.unconverged());
  MYOKNEE_FIGURE("unconverged_with_retries", b.unconverged());
  MYOKNEE_FIGURE("frames_retried", retriedFrames);
  EXPECT_GE(a.unconverged(), 6);  // 8 of 15, from 0.77 s on (each failure starts the next frame off)
  EXPECT_EQ(b.unconverged(), 0);
  EXPECT_GE(retriedFrames, 3);  // 5
  EXPECT_LE(retriedFrames, 8);
  ASSERT_GE(firstFailure, 5);   // 7 (0.77 s)
  // Up to the first frame one attempt does not converge, the two runs are the same, bit for bit.
  for (int f = 0; f < firstFailure; ++f) {
    EXPECT_EQ(b.frames[static_cast<size_t>(f)].attempts, 1);
    EXPECT_EQ((a.q.row(f) - b.q.row(f)).cwiseAbs().maxCoeff(), 0.0) << f;
    EXPECT_EQ((a.activation.row(f) - b.activation.row(f)).cwiseAbs().maxCoeff(), 0.0) << f;
  }
  // A retried frame's solution satisfies the same equations: its residuals are as small as a first
  // attempt's (N, N·m).
  for (const auto& f : b.frames) {
    EXPECT_LT(f.maxResidualForce, 0.05) << f.time;
    EXPECT_LT(f.maxResidualMoment, 0.05) << f.time;
  }
}
