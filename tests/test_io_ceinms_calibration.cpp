// CEINMS's run files (io/ceinms_calibration.h): a trial's inputData tables read for the DoFs asked
// for (CEINMS's Running1: lmt, EMG, external torques and the moment arms of two of its four DoFs),
// and a DoF without a moment-arm file named as an error. The run files' other readers are covered
// by the calibration, execution and CLI tests that read CEINMS's files.
#include "myoknee/io/ceinms_calibration.h"

#include "shared_data.h"

#include <gtest/gtest.h>

using namespace myoknee;

TEST(CeinmsCalibrationFiles, TrialTablesOfTheDofsAskedFor) {
  MYOKNEE_REQUIRE_DATA("ceinms/reference-calibration/inputData__Running1_.xml");
  const io::CeinmsInputData in = io::readCeinmsInputData(test::dataPath("ceinms/reference-calibration/inputData__Running1_.xml"));
  const io::CeinmsTrialTables t = io::readCeinmsTrialTables(in, {"R_knee_fe", "R_hip_fe"}, "Running1");
  EXPECT_EQ(t.files.lmtFile, in.lmtFile);
  ASSERT_EQ(t.momentArms.size(), 2u);
  ASSERT_EQ(t.momentArmFiles.size(), 2u);
  EXPECT_NE(t.momentArmFiles[0].find("R_knee_feMa.sto"), std::string::npos);
  EXPECT_NE(t.momentArmFiles[1].find("R_hip_feMa.sto"), std::string::npos);
  EXPECT_GT(t.lmt.rows(), 10);
  EXPECT_EQ(t.momentArms[0].rows(), t.lmt.rows());
  EXPECT_GT(t.excitations.rows(), t.lmt.rows());  // EMG sampled faster than the kinematics
  EXPECT_GE(t.externalTorques.column("R_knee_fe_moment"), 0);
  test::expectInputError([&] { io::readCeinmsTrialTables(in, {"R_knee_fe", "L_knee_fe"}, "Running1"); },
                         {"Running1", "<momentArmsFiles>", "no moment-arm file for DoF L_knee_fe"});
}
