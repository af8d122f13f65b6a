// One trial of CEINMS users' files prepared for the open-loop simulation (muscle/ceinms_trial.h),
// on small tables built here: lmt at 100 Hz, EMG at 1 kHz with a 15 ms delay, two MTUs of which one
// spans the DoF and one has no EMG. The pairing of frames and EMG samples, the moment arms of the
// DoF's MTUs only, the external moments by column name, the generator's weighted sums, and the
// errors and warnings of bad tables. On CEINMS's data the calibration and the execution tests cover it.
#include "myoknee/muscle/ceinms_trial.h"

#include "shared_data.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace myoknee;

namespace {

struct Inputs {
  io::CeinmsSubject subject;
  io::CeinmsExcitationMap map;
  io::CeinmsTrialTables tables;
};

Inputs inputs() {
  Inputs in;
  in.subject.emDelay = 0.015;
  in.subject.dofs.push_back({"knee", {"vas"}});
  in.map.inputs = {"ch1", "ch2"};
  in.map.outputs = {"vas", "ilio"};
  in.map.terms = {{{0, 0.5}, {1, 0.25}}, {}};
  std::vector<double> frames, samples;
  for (int f = 0; f < 20; ++f) frames.push_back(0.1 + 0.01 * f);
  for (int s = 0; s < 400; ++s) samples.push_back(0.001 * s);
  io::CeinmsTrialTables& t = in.tables;
  t.files.lmtFile = "lmt.sto";
  t.files.excitationsFile = "emg.sto";
  t.files.externalTorquesFile = "id.sto";
  t.lmt = io::makeTable("lmt", {"ilio", "vas"}, frames);
  t.externalTorques = io::makeTable("id", {"hip_moment", "knee_moment"}, frames);
  t.momentArmFiles = {"ma_knee.sto"};
  t.momentArms = {io::makeTable("ma", {"vas", "ilio"}, frames)};
  for (int f = 0; f < 20; ++f) {
    t.lmt.data(f, 0) = 0.2 + 0.001 * f;
    t.lmt.data(f, 1) = 0.4 + 0.002 * f;
    t.externalTorques.data(f, 0) = -f;
    t.externalTorques.data(f, 1) = 10 + f;
    t.momentArms[0].data(f, 0) = 0.04;
    t.momentArms[0].data(f, 1) = 0.07;  // ilio is not in the knee's set: ignored
  }
  t.excitations = io::makeTable("emg", {"ch2", "ch1"}, samples);  // columns in another order than the generator's
  for (int s = 0; s < 400; ++s) {
    t.excitations.data(s, 0) = 0.2 + 0.1 * std::sin(0.01 * s);
    t.excitations.data(s, 1) = 0.5 + 0.1 * std::cos(0.02 * s);
  }
  return in;
}

muscle::OpenLoopTrial make(const Inputs& in, std::vector<std::string>& warnings) {
  return muscle::makeCeinmsOpenLoopTrial(in.subject, in.map, {"vas", "ilio"}, {"knee"}, "trial1", in.tables, warnings);
}

}  // namespace

TEST(CeinmsTrial, FramesPairedWithTheDelayedEmgAndColumnsByName) {
  const Inputs in = inputs();
  std::vector<std::string> warnings;
  const muscle::OpenLoopTrial t = make(in, warnings);
  EXPECT_TRUE(warnings.empty());
  ASSERT_EQ(t.frames(), 20);
  EXPECT_EQ(t.samples(), 400);
  for (long f = 0; f < t.frames(); ++f) {
    const auto k = static_cast<size_t>(f);
    // The first sample with t_s + 0.015 ≥ t_f − 1e-4: t_s = t_f − 0.015 (to the sample grid).
    const long s = t.frameSample[k];
    EXPECT_GE(0.001 * s + 0.015, t.frameTime[k] - 1e-4) << f;
    EXPECT_LT(0.001 * (s - 1) + 0.015, t.frameTime[k] - 1e-4) << f;
    EXPECT_EQ(t.lmt(f, 0), in.tables.lmt.data(f, 1));  // vas
    EXPECT_EQ(t.lmt(f, 1), in.tables.lmt.data(f, 0));  // ilio
    EXPECT_EQ(t.momentArm[0](f, 0), 0.04);
    EXPECT_EQ(t.momentArm[0](f, 1), 0.0);  // not in the DoF's mtuNameSet
    EXPECT_EQ(t.idMoment(f, 0), 10 + f);    // knee_moment
  }
  for (long s = 0; s < t.samples(); ++s) {
    EXPECT_DOUBLE_EQ(t.excitation(s, 0), 0.5 * in.tables.excitations.data(s, 1) + 0.25 * in.tables.excitations.data(s, 0));
    EXPECT_EQ(t.excitation(s, 1), 0.0);
  }
  EXPECT_EQ(t.hasExcitation, (std::vector<char>{1, 0}));
}

TEST(CeinmsTrial, BadTablesAreErrorsAndOddEmgIsNamed) {
  std::vector<std::string> warnings;
  Inputs in = inputs();
  in.tables.momentArms[0] = io::makeTable("ma", {"vas"}, std::vector<double>(19, 0.1));
  test::expectInputError([&] { make(in, warnings); }, {"ma_knee.sto", "has 19 rows, the lmt file 20"});
  in = inputs();
  in.tables.momentArms[0].time[3] += 0.001;
  test::expectInputError([&] { make(in, warnings); }, {"ma_knee.sto", "row 4", "time differs"});
  in = inputs();
  in.tables.externalTorques.labels = {"hip_moment", "ankle_moment"};
  test::expectInputError([&] { make(in, warnings); }, {"id.sto", "no column knee_moment or knee"});
  in = inputs();
  in.tables.excitations = io::makeTable("emg", {"ch1", "ch2"}, std::vector<double>{0, 0.001, 0.002});
  test::expectInputError([&] { make(in, warnings); }, {"emg.sto", "the EMG ends before the lmt frame at t = 0.1"});
  in = inputs();
  in.map.outputs = {"vas", "other"};
  test::expectInputError([&] { make(in, warnings); }, {"excitation generator", "no <excitation> for MTU ilio"});
  in = inputs();
  in.subject.dofs[0].name = "hip";
  test::expectInputError([&] { make(in, warnings); }, {"<dofSet>", "no DoF named 'knee'"});
  // A channel with no signal and an excitation above 1: warnings, not errors.
  in = inputs();
  in.tables.excitations.data.col(0).setConstant(0.3);  // ch2
  in.tables.excitations.data.col(1).setConstant(1.9);  // ch1: 0.5·1.9 + 0.25·0.3 > 1
  warnings.clear();
  (void)make(in, warnings);
  ASSERT_EQ(warnings.size(), 3u);
  EXPECT_NE(warnings[0].find("emg.sto: EMG channel ch1 has no signal (constant 1.9); the excitation of vas"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[2].find("trial1: the excitation of vas leaves [0, 1]"), std::string::npos) << warnings[2];
}
