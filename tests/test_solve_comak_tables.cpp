// COMAK's output tables (solve/comak_tables.h) from a result written here on the demo leg's 12-DoF
// knee (no data files, no solve): columns, labels, units and the status codes they state.
#include "myoknee/demo/demo_knee.h"
#include "myoknee/model/model.h"
#include "myoknee/solve/comak_tables.h"
#include "myoknee/units.h"

#include <gtest/gtest.h>

#include <string>

using namespace myoknee;

namespace {

/// Two frames: the first converged, the second not (line search failed after a retry); muscles
/// 0 and 2 and reserve 1 optimised.
solve::ComakResult handWrittenResult(const model::Model& m) {
  solve::ComakResult r;
  r.muscles = {model::MuscleId{0}, model::MuscleId{2}};
  r.reserves = {model::ActuatorId{1}};
  r.time = {0.5, 0.51};
  r.q = Eigen::MatrixXd::Zero(2, m.numCoordinates());
  for (int c = 0; c < m.numCoordinates(); ++c) r.q(0, c) = 0.01 * (c + 1), r.q(1, c) = -0.02 * (c + 1);
  r.qdot = Eigen::MatrixXd::Zero(2, m.numCoordinates());
  r.activation = (Eigen::MatrixXd(2, 3) << 0.1, 0.2, 3.0, 0.4, 0.5, -6.0).finished();
  r.force = (Eigen::MatrixXd(2, 3) << 100, 200, 3, 400, 500, -6).finished();
  r.frames.resize(2);
  r.frames[0].time = 0.5;
  r.frames[0].status = solve::SolveStatus::Converged;
  r.frames[0].iterations = 3;
  r.frames[0].maxPrimaryUdotError = 0.2;
  r.frames[0].maxSecondaryUdotError = 0.7;
  r.frames[0].maxResidualForce = 0.01;
  r.frames[0].maxResidualMoment = 0.02;
  r.frames[0].lastStep = 1e-5;
  r.frames[1] = r.frames[0];
  r.frames[1].time = 0.51;
  r.frames[1].status = solve::SolveStatus::LineSearchFailed;
  r.frames[1].iterations = 31;
  r.frames[1].maxPrimaryUdotError = 4.5;
  r.frames[1].attempts = 2;
  return r;
}

}  // namespace

TEST(ComakTables, ConvergenceTableSplitsTheErrorsAndStatesTheStatusCodes) {
  const auto m = model::compile(demo::makeDemoKneeLegSpec());
  const solve::ComakResult r = handWrittenResult(*m);
  const io::Table t = solve::comakConvergenceTable(r);
  ASSERT_EQ(t.rows(), 2);
  EXPECT_EQ(t.time, r.time);
  const auto at = [&](Eigen::Index f, const char* column) { return t.data(f, t.requireColumn(column)); };
  EXPECT_EQ(at(0, "converged"), 1);
  EXPECT_EQ(at(1, "converged"), 0);
  EXPECT_EQ(at(0, "status"), 0);
  EXPECT_EQ(at(1, "status"), 2);  // line search failed, as every solver writes it (solve_status.h)
  EXPECT_EQ(at(1, "iterations"), 31);
  EXPECT_EQ(at(1, "attempts"), 2);
  EXPECT_EQ(at(0, "max_udot_error"), 0.7);  // the larger of primary and secondary
  EXPECT_EQ(at(1, "max_udot_error"), 4.5);
  EXPECT_EQ(at(1, "max_primary_udot_error"), 4.5);
  EXPECT_EQ(at(1, "max_secondary_udot_error"), 0.7);
  EXPECT_EQ(at(0, "max_residual_force"), 0.01);
  EXPECT_EQ(at(0, "max_residual_moment"), 0.02);
  EXPECT_EQ(at(0, "last_step"), 1e-5);
  ASSERT_EQ(t.comments.size(), 1u);
  EXPECT_NE(t.comments[0].find("0 converged, 1 iteration limit, 2 line search failed, 3 QP failed"), std::string::npos) << t.comments[0];
}

TEST(ComakTables, ActuatorTablesNameTheMusclesThenTheReservesAsComakDoes) {
  const auto m = model::compile(demo::makeDemoKneeLegSpec());
  const solve::ComakResult r = handWrittenResult(*m);
  for (bool forces : {false, true}) {
    const io::Table t = solve::comakActuatorTable(*m, r, forces);
    ASSERT_EQ(t.labels.size(), 3u);
    EXPECT_EQ(t.labels[0], "/forceset/" + m->muscles()[0].name);
    EXPECT_EQ(t.labels[1], "/forceset/" + m->muscles()[2].name);
    EXPECT_EQ(t.labels[2], "/forceset/" + m->actuators()[1].name);
    EXPECT_EQ(t.data, forces ? r.force : r.activation);
  }
}

TEST(ComakTables, ValuesTableHasEveryCoordinateRotationsInDegrees) {
  const auto m = model::compile(demo::makeDemoKneeLegSpec());
  const solve::ComakResult r = handWrittenResult(*m);
  const io::Table t = solve::comakValuesTable(*m, r);
  ASSERT_EQ(static_cast<int>(t.labels.size()), m->numCoordinates());
  EXPECT_TRUE(t.inDegrees);
  for (const char* name : {"knee_angle_r", "knee_add_r", "pf_flex_r"}) {
    const int c = m->requireCoordinate(name, "test").value;
    ASSERT_EQ(t.labels[static_cast<size_t>(c)], name);
    EXPECT_DOUBLE_EQ(t.data(1, c), r.q(1, c) * kRadToDeg) << name;
  }
  for (const char* name : {"knee_tx_r", "pf_ty_r", "pelvis_ty"}) {
    const int c = m->requireCoordinate(name, "test").value;
    EXPECT_EQ(t.data(1, c), r.q(1, c)) << name;  // metres
  }
}
