// Coordinates from a motion file (mechanics/kinematics.h, coordinatesFromTable): a coupler's
// dependent coordinate missing from the file follows from its independent one.
#include "shared_data.h"

#include "myoknee/error.h"
#include "myoknee/io/osim.h"
#include "myoknee/io/table.h"
#include "myoknee/mechanics/kinematics.h"
#include "myoknee/model/model.h"

#include <gtest/gtest.h>

namespace myoknee {
namespace {

// ps GC5's walker knee: knee_angle_l_beta = f(knee_angle_l) by a CoordinateCouplerConstraint. The
// upstream IK file has the column; without it the value is the coupler's, which is what the file
// holds (OpenSim wrote the constrained state).
TEST(CoordinatesFromTable, CouplersDependentCoordinateMissingFromTheFileFollowsItsIndependent) {
  MYOKNEE_REQUIRE_DATA("ps/ik/PS_ngait_og_ss1_kinematics.mot");
  const auto model = model::compile(io::readOsim(test::dataPath("ps/models/GC5.osim")), model::CompileOptions::withoutContact());
  const io::Table full = io::readSto(test::dataPath("ps/ik/PS_ngait_og_ss1_kinematics.mot"));
  const Eigen::MatrixXd q = mechanics::coordinatesFromTable(*model, full);
  io::Table cut = full;
  const int c = cut.column("knee_angle_l_beta");
  ASSERT_GE(c, 0);
  cut.labels.erase(cut.labels.begin() + c);
  Eigen::MatrixXd d(cut.data.rows(), cut.data.cols() - 1);
  d << cut.data.leftCols(c), cut.data.rightCols(cut.data.cols() - c - 1);
  cut.data = d;
  Eigen::MatrixXd q2 = mechanics::coordinatesFromTable(*model, cut);
  const int beta = model->requireCoordinate("knee_angle_l_beta", "test").value;
  const double worst = (q.col(beta) - q2.col(beta)).cwiseAbs().maxCoeff();
  std::printf("knee_angle_l_beta from its coupler against the file's: largest difference %.3g rad over %ld rows\n", worst,
              static_cast<long>(q.rows()));
  EXPECT_EQ(worst, 0.0);  // GC5's coupler is the identity: the file's own value
  q2.col(beta).setZero();
  Eigen::MatrixXd others = q;
  others.col(beta).setZero();
  EXPECT_EQ((others - q2).cwiseAbs().maxCoeff(), 0.0);  // every other coordinate as read
  // An uncoupled, unlocked coordinate still has to be in the file.
  io::Table noKnee = full;
  noKnee.labels[static_cast<size_t>(noKnee.column("knee_angle_l"))] = "something_else";
  EXPECT_THROW(mechanics::coordinatesFromTable(*model, noKnee), InputError);
}

}  // namespace
}  // namespace myoknee
