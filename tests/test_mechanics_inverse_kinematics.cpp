// Inverse kinematics: the chain-rule Jacobian, recovery of known coordinates on the demo model,
// and reference checks against OpenSim/COMAK IK results on the shared data.
#include "myoknee/demo/demo_model.h"
#include "myoknee/error.h"
#include "myoknee/io/ik_settings.h"
#include "myoknee/io/osim.h"
#include "myoknee/io/table.h"
#include "myoknee/io/trc.h"
#include "myoknee/mechanics/inverse_kinematics.h"
#include "myoknee/mechanics/kinematics.h"
#include "myoknee/model/data.h"
#include "figures.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

using namespace myoknee;
using mechanics::IKProblem;

namespace {

constexpr double kDeg = M_PI / 180.0;

/// The demo leg with hip rotation made a coupler-dependent function of knee flexion.
model::ModelSpec demoWithCoupler() {
  model::ModelSpec s = demo::makeDemoLegSpec();
  model::CouplerConstraintSpec c;
  c.name = "hip_rotation_follows_knee";
  c.independentCoordinates = {"knee_angle_r"};
  c.dependentCoordinate = "hip_rotation_r";
  c.function.kind = model::FunctionSpec::Kind::Polynomial;
  c.function.coefficients = {0.1, -0.2, 0.05};
  c.scaleFactor = 1.5;
  s.couplers.push_back(c);
  return s;
}

/// Noise-free markers of the demo trial's true coordinates (couplers applied to the truth).
io::MarkerTable exactMarkers(const model::Model& m, const io::Table& truth, Eigen::MatrixXd& qTrue) {
  model::Data d(m);
  io::MarkerTable mk;
  mk.source = "<exact>";
  for (const auto& mm : m.markers()) mk.markers.push_back(mm.name);
  mk.time = truth.time;
  mk.xyz.resize(truth.rows(), 3 * m.numMarkers());
  qTrue.resize(truth.rows(), m.numCoordinates());
  const Eigen::MatrixXd qTruthSI = mechanics::coordinatesFromTable(m, truth);
  for (Eigen::Index r = 0; r < truth.rows(); ++r) {
    d.q = qTruthSI.row(r).transpose();
    mechanics::applyCouplers(m, d.q);
    qTrue.row(r) = d.q.transpose();
    mechanics::calcPositionKinematics(m, d);
    mechanics::calcMarkerPositions(m, d);
    for (int i = 0; i < m.numMarkers(); ++i)
      for (int a = 0; a < 3; ++a) mk.xyz(r, 3 * i + a) = d.markers_G[i][a];
  }
  return mk;
}

double degreesOrMetres(const model::Coordinate& c) { return c.motionType == model::MotionType::Rotational ? 1 / kDeg : 1.0; }

}  // namespace

TEST(InverseKinematics, ResidualJacobianWithCouplerMatchesFiniteDifferences) {
  auto m = model::compile(demoWithCoupler());
  ASSERT_EQ(m->couplers().size(), 1u);
  auto trial = demo::makeDemoTrial(*m, 0.2);
  IKProblem p = mechanics::makeIKProblem(*m, trial.markers, nullptr);
  mechanics::IKWorkspace ws(*m, p);
  ASSERT_EQ(ws.free.size(), 10u);  // hip_rotation_r is dependent
  model::Data d(*m);
  d.q = mechanics::coordinatesFromTable(*m, trial.coordinates).row(5).transpose();
  // Full marker positions as functions of the free variables z, with couplers applied.
  auto markersAt = [&](const Eigen::VectorXd& z) {
    for (size_t k = 0; k < ws.free.size(); ++k) d.q[ws.free[k]] = z[k];
    mechanics::applyCouplers(*m, d.q);
    mechanics::calcPositionKinematics(*m, d);
    mechanics::calcMarkerPositions(*m, d);
    Eigen::VectorXd x(3 * m->numMarkers());
    for (int i = 0; i < m->numMarkers(); ++i)
      for (int a = 0; a < 3; ++a) x[3 * i + a] = d.markers_G[i][a];
    return x;
  };
  Eigen::VectorXd z(ws.free.size());
  for (size_t k = 0; k < ws.free.size(); ++k) z[k] = d.q[ws.free[k]];
  markersAt(z);
  mechanics::calcMarkerJacobian(*m, d);
  // Chain rule: ∂x/∂z = ∂x/∂q · ∂q/∂z with the coupler slope on the dependent row.
  Eigen::MatrixXd dq_dz = Eigen::MatrixXd::Zero(m->numCoordinates(), z.size());
  for (Eigen::Index k = 0; k < z.size(); ++k) dq_dz(ws.free[k], k) = 1;
  const auto& c = m->couplers()[0];
  dq_dz.row(c.dependent.value) = c.scale * c.function->calc(d.q[c.independent.value], 1) * dq_dz.row(c.independent.value);
  const Eigen::MatrixXd J = d.markerJacobian * dq_dz;
  double worst = 0;
  for (Eigen::Index k = 0; k < z.size(); ++k) {
    const double h = 1e-6;
    Eigen::VectorXd zp = z, zm = z;
    zp[k] += h;
    zm[k] -= h;
    const Eigen::VectorXd fd = (markersAt(zp) - markersAt(zm)) / (2 * h);
    worst = std::max(worst, (fd - J.col(k)).lpNorm<Eigen::Infinity>());
  }
  std::printf("marker Jacobian with coupler vs central differences: max |diff| = %.3g m/rad\n", worst);
  EXPECT_LT(worst, 1e-9);  // achieved 1.1e-10 (the differences' truncation and round-off)
}

TEST(InverseKinematics, RecoversExactCoordinatesOnDemoModel) {
  auto m = model::compile(demoWithCoupler());
  auto trial = demo::makeDemoTrial(*m, 0.5);
  Eigen::MatrixXd qTrue;
  io::MarkerTable mk = exactMarkers(*m, trial.coordinates, qTrue);
  IKProblem p = mechanics::makeIKProblem(*m, mk, nullptr);
  auto res = mechanics::runInverseKinematics(*m, mk, p, mk.time.front(), mk.time.back());
  ASSERT_EQ(res.coordinates.rows(), static_cast<Eigen::Index>(mk.time.size()));
  double worst = 0;
  int maxIter = 0;
  const Eigen::MatrixXd qSolved = mechanics::coordinatesFromTable(*m, res.coordinates);
  for (Eigen::Index r = 0; r < res.coordinates.rows(); ++r) {
    EXPECT_TRUE(res.status[r].converged) << "frame " << r << " iterations " << res.status[r].iterations;
    maxIter = std::max(maxIter, res.status[r].iterations);
    const Eigen::VectorXd q = qSolved.row(r).transpose();
    worst = std::max(worst, (q - qTrue.row(r).transpose()).lpNorm<Eigen::Infinity>());
  }
  std::printf("noise-free demo IK: max |q - q_true| = %.3g (rad or m), max marker error %.3g m, max iterations %d (first frame %d)\n",
              worst, res.markerErrors.data.col(2).maxCoeff(), maxIter, res.status[0].iterations);
  EXPECT_LT(worst, 1e-10);  // achieved 5.3e-13
  EXPECT_LT(res.markerErrors.data.col(2).maxCoeff(), 1e-12);  // achieved 6e-14 m
}

TEST(InverseKinematics, NoisyMarkersGivePlausibleCoordinatesAndKeepBounds) {
  auto m = model::compile(demo::makeDemoLegSpec());
  auto trial = demo::makeDemoTrial(*m, 1.0);
  IKProblem p = mechanics::makeIKProblem(*m, trial.markers, nullptr);
  // Drop one marker in a few frames: NaN samples are skipped.
  for (int r = 10; r < 20; ++r) trial.markers.xyz.block<1, 3>(r, 0).setConstant(std::nan(""));
  auto res = mechanics::runInverseKinematics(*m, trial.markers, p, 0.0, 1.0);
  double worstAngle = 0, worstTrans = 0;
  const Eigen::MatrixXd qTruthSI = mechanics::coordinatesFromTable(*m, trial.coordinates);
  const Eigen::MatrixXd qSolved = mechanics::coordinatesFromTable(*m, res.coordinates);
  for (Eigen::Index r = 0; r < res.coordinates.rows(); ++r) {
    EXPECT_TRUE(res.status[r].converged) << "frame " << r;
    const Eigen::VectorXd q = qSolved.row(r).transpose();
    const Eigen::VectorXd qt = qTruthSI.row(r).transpose();
    for (int i = 0; i < m->numCoordinates(); ++i) {
      const auto& c = m->coordinates()[i];
      if (c.clamped) {
        EXPECT_GE(q[i], c.rangeMin - 1e-12);
        EXPECT_LE(q[i], c.rangeMax + 1e-12);
      }
      if (c.motionType == model::MotionType::Rotational) worstAngle = std::max(worstAngle, std::abs(q[i] - qt[i]) / kDeg);
      else worstTrans = std::max(worstTrans, std::abs(q[i] - qt[i]));
    }
  }
  std::printf("1 mm noise demo IK: max angle error %.3f deg, max translation error %.2f mm, mean RMS %.3f mm\n", worstAngle,
              1e3 * worstTrans, 1e3 * res.markerErrors.data.col(1).mean());
  EXPECT_LT(worstAngle, 2.0);     // achieved 1.35°
  EXPECT_LT(worstTrans, 0.0025);  // achieved 1.92 mm
  // The RMS marker error of a least-squares fit to 1 mm (SD per axis) noise: below sqrt(3) mm.
  EXPECT_LT(res.markerErrors.data.col(1).mean(), 0.0018);
}

TEST(InverseKinematics, ClampedCoordinateStaysAtBound) {
  auto spec = demo::makeDemoLegSpec();
  auto m0 = model::compile(spec, model::CompileOptions::withoutContact());
  auto trial = demo::makeDemoTrial(*m0, 0.3);
  // Narrow the knee range below the motion: the solution must sit on the bound.
  for (auto& c : spec.coordinates)
    if (c.name == "knee_angle_r") { c.rangeMin = 0.0; c.rangeMax = 0.2; }
  auto m = model::compile(spec, model::CompileOptions::withoutContact());
  IKProblem p = mechanics::makeIKProblem(*m, trial.markers, nullptr);
  auto res = mechanics::runInverseKinematics(*m, trial.markers, p, 0.0, 0.3);
  const int k = m->findCoordinate("knee_angle_r")->value;
  for (Eigen::Index r = 0; r < res.coordinates.rows(); ++r) {
    EXPECT_TRUE(res.status[r].converged) << "frame " << r;
    EXPECT_LE(res.coordinates.data(r, k) * kDeg, 0.2 + 1e-12);
    EXPECT_GE(res.coordinates.data(r, k) * kDeg, -1e-12);
  }
}

TEST(InverseKinematics, BadInputIsAnInputError) {
  auto m = model::compile(demo::makeDemoLegSpec());
  auto trial = demo::makeDemoTrial(*m, 0.2);
  io::MarkerTable none = trial.markers;
  for (auto& n : none.markers) n += "_other";
  EXPECT_THROW(mechanics::makeIKProblem(*m, none, nullptr), InputError);
  IKProblem p = mechanics::makeIKProblem(*m, trial.markers, nullptr);
  EXPECT_THROW(mechanics::runInverseKinematics(*m, trial.markers, p, 0.0, 5.0), InputError);
  io::IKTaskSet tasks;
  tasks.coordinates.push_back({"no_such_coordinate", true, 1.0, io::IKCoordinateTask::ValueType::DefaultValue, 0.0});
  EXPECT_THROW(mechanics::makeIKProblem(*m, trial.markers, &tasks), InputError);
}

TEST(InverseKinematics, CoordinateTaskPullsTowardsManualValue) {
  auto m = model::compile(demo::makeDemoLegSpec());
  auto trial = demo::makeDemoTrial(*m, 0.1);
  io::IKTaskSet tasks;
  for (const auto& mm : m->markers()) tasks.markers.push_back({mm.name, true, 1.0});
  tasks.coordinates.push_back({"ankle_angle_r", true, 1e6, io::IKCoordinateTask::ValueType::ManualValue, 20.0});
  IKProblem p = mechanics::makeIKProblem(*m, trial.markers, &tasks);
  auto res = mechanics::runInverseKinematics(*m, trial.markers, p, 0.0, 0.1);
  const int k = m->findCoordinate("ankle_angle_r")->value;
  for (Eigen::Index r = 0; r < res.coordinates.rows(); ++r) EXPECT_NEAR(res.coordinates.data(r, k), 20.0, 0.05);
}

// ---- Reference checks on the shared data. ----

namespace {

struct JamWalking {
  std::unique_ptr<const model::Model> model;
  io::IKSettings settings;
  io::MarkerTable markers;
  io::Table reference, referenceErrors;
  IKProblem problem;
};

JamWalking loadJamWalking(bool withCouplers) {
  JamWalking j;
  model::ModelSpec spec = io::readOsim(test::dataPath("jam-walking/model/lenhart2015.osim"));
  io::readMarkerSet(test::dataPath("jam-walking/model/lenhart2015_markers.xml"), spec);
  j.settings = io::readIKSettings(test::dataPath("jam-walking/reference/inputs/comak_inverse_kinematics_settings.xml"));
  if (withCouplers)
    io::addSecondaryCouplers(test::dataPath("jam-walking/reference/results/comak-inverse-kinematics/secondary_coordinate_constraint_functions.xml"),
                             j.settings.secondaryCoupledCoordinate, spec);
  j.model = model::compile(spec, model::CompileOptions::withoutContact());
  j.markers = io::readTrc(test::dataPath("jam-walking/motion/overground_17.trc"));
  j.reference = io::readSto(test::dataPath("jam-walking/reference/results/comak-inverse-kinematics/overground_17_ik.mot"));
  j.referenceErrors = io::readSto(test::dataPath("jam-walking/reference/results/comak-inverse-kinematics/walking_ik_marker_errors.sto"));
  j.problem = mechanics::makeIKProblem(*j.model, j.markers, &j.settings.tasks);
  return j;
}

}  // namespace

TEST(InverseKinematicsReference, JamWalkingMarkerErrorsAtOpenSimCoordinates) {
  MYOKNEE_REQUIRE_DATA("jam-walking/model/lenhart2015.osim");
  MYOKNEE_REQUIRE_DATA("jam-walking/reference/results/comak-inverse-kinematics/walking_ik_marker_errors.sto");
  JamWalking j = loadJamWalking(false);
  // ankle_l turns through a SimmSpline y = -x: OpenSim makes ankle_flex_l Coupled and writes it
  // in radians in the .mot although the header says inDegrees=yes.
  EXPECT_EQ(j.model->coordinate(*j.model->findCoordinate("ankle_flex_l")).motionType, model::MotionType::Coupled);
  EXPECT_EQ(j.model->coordinate(*j.model->findCoordinate("ankle_flex_r")).motionType, model::MotionType::Rotational);
  std::printf("tracked markers: %zu of %d model markers, %zu in the trc\n", j.problem.markers.size(), j.model->numMarkers(),
              j.markers.markers.size());
  const io::Table ours = mechanics::calcMarkerErrorTable(*j.model, j.markers, j.problem, j.reference);
  ASSERT_EQ(ours.rows(), j.referenceErrors.rows());
  double dTotal = 0, dRms = 0, dMax = 0;
  for (Eigen::Index r = 0; r < ours.rows(); ++r) {
    ASSERT_NEAR(ours.time[r], j.referenceErrors.time[r], 1e-9);
    dTotal = std::max(dTotal, std::abs(ours.data(r, 0) - j.referenceErrors.data(r, 0)));
    dRms = std::max(dRms, std::abs(ours.data(r, 1) - j.referenceErrors.data(r, 1)));
    dMax = std::max(dMax, std::abs(ours.data(r, 2) - j.referenceErrors.data(r, 2)));
  }
  std::printf("jam-walking, %ld frames: max |dRMS| = %.3g m, max |dmax| = %.3g m, max |dtotal| = %.3g m^2\n",
              static_cast<long>(ours.rows()), dRms, dMax, dTotal);
  std::printf("frame 0: ours total %.8f RMS %.8f max %.8f; OpenSim %.8f %.8f %.8f\n", ours.data(0, 0), ours.data(0, 1),
              ours.data(0, 2), j.referenceErrors.data(0, 0), j.referenceErrors.data(0, 1), j.referenceErrors.data(0, 2));
  MYOKNEE_FIGURE("worst_rms_difference_m", dRms);
  MYOKNEE_FIGURE("worst_max_difference_m", dMax);
  // Achieved 5.2e-9 m (RMS), 1.2e-8 m (max), 5.5e-9 m²: the reference's 8 decimals, and those of
  // the coordinates it was computed from.
  EXPECT_LT(dRms, 2e-8);
  EXPECT_LT(dMax, 5e-8);
  EXPECT_LT(dTotal, 2e-8);
}

TEST(InverseKinematicsReference, JamWalkingFromTheDefaultPoseReachesOpenSimsMarkerErrors) {
  MYOKNEE_REQUIRE_DATA("jam-walking/model/lenhart2015.osim");
  MYOKNEE_REQUIRE_DATA("jam-walking/reference/results/comak-inverse-kinematics/walking_ik_marker_errors.sto");
  // The reference .mot does not follow COMAK's secondary coupler functions (knee_tx_r differs by
  // 2 cm from the spline at frame 0; the patella stays at its defaults, which it would only do if
  // it were free and unobserved), so the reference IK ran with free secondary coordinates:
  // solve the same problem. The whole trial as the tool runs it, away from OpenSim's answer:
  // frame 0 from the model's default pose (pelvis at the origin, 55 deg or m from OpenSim's
  // coordinates), each next frame from our previous solution.
  JamWalking j = loadJamWalking(false);
  const auto res = mechanics::runInverseKinematics(*j.model, j.markers, j.problem, j.reference.time.front(), j.reference.time.back());
  ASSERT_EQ(res.markerErrors.rows(), j.referenceErrors.rows());
  const Eigen::Index n = res.markerErrors.rows();
  model::Data d(*j.model);
  mechanics::IKWorkspace ws(*j.model, j.problem);
  const Eigen::MatrixXd qReference = mechanics::coordinatesFromTable(*j.model, j.reference);
  double startAway = 0;
  for (int k : ws.free)
    startAway = std::max(startAway, std::abs(j.model->coordinates()[k].defaultValue - qReference(0, k)) * degreesOrMetres(j.model->coordinates()[k]));
  int converged = 0, lower = 0;
  double dRms = 0, dMax = 0, rmsExcess = -1, worstRatioAfterFirst = 0, ratioFirst = 0;
  for (Eigen::Index r = 0; r < n; ++r) {
    converged += res.status[r].converged;
    dRms = std::max(dRms, std::abs(res.markerErrors.data(r, 1) - j.referenceErrors.data(r, 1)));
    dMax = std::max(dMax, std::abs(res.markerErrors.data(r, 2) - j.referenceErrors.data(r, 2)));
    rmsExcess = std::max(rmsExcess, res.markerErrors.data(r, 1) - j.referenceErrors.data(r, 1));
    d.q = qReference.row(r).transpose();
    const Eigen::Index f = mechanics::frameRange(j.markers, j.reference.time[r], j.reference.time[r]).first;
    const double ratio = res.status[r].cost / mechanics::calcIKCost(*j.model, d, j.problem, j.markers, f);
    (r == 0 ? ratioFirst : worstRatioAfterFirst) = std::max(r == 0 ? ratioFirst : worstRatioAfterFirst, ratio);
    lower += ratio < 1;
  }
  std::printf("jam-walking IK, %ld frames, frame 0 started %.1f deg or m from OpenSim's answer: %d converged; cost / OpenSim's "
              "cost %.7f at frame 0, at most %.7f after it (lower at %d frames); marker RMS at most %.3g m above OpenSim's, "
              "max |dRMS| %.3g m, max |dmax| %.3g m\n", static_cast<long>(n), startAway, converged, ratioFirst,
              worstRatioAfterFirst, lower, rmsExcess, dRms, dMax);
  MYOKNEE_FIGURE("start_away", startAway);
  MYOKNEE_FIGURE("converged", converged);
  MYOKNEE_FIGURE("cost_ratio_frame_0", ratioFirst);
  MYOKNEE_FIGURE("worst_cost_ratio_after_frame_0", worstRatioAfterFirst);
  MYOKNEE_FIGURE("frames_below_opensims_cost", lower);
  MYOKNEE_FIGURE("rms_excess_m", rmsExcess);
  MYOKNEE_FIGURE("worst_rms_difference_m", dRms);
  MYOKNEE_FIGURE("worst_max_difference_m", dMax);
  // OpenSim stopped at its ik_accuracy of 1e-5: from frame 1 on our minimum is below its cost
  // (the marker errors differ by up to 0.17 mm RMS, 2.6 mm max, mostly through the poorly observed
  // forearm rotations). Frame 0, from the default pose, ends in a neighbouring minimum 0.16 % above.
  EXPECT_GT(startAway, 10.0);
  EXPECT_EQ(converged, n);
  EXPECT_LT(worstRatioAfterFirst, 1.0);
  EXPECT_EQ(lower, n - 1);
  EXPECT_LT(ratioFirst, 1.003);
  EXPECT_LT(rmsExcess, 1e-4);
  EXPECT_LT(dRms, 3e-4);
  EXPECT_LT(dMax, 5e-3);

  // OpenSim's answer polished by our solver (started at it) is the minimum the trial reached from
  // the default pose: the same marker errors.
  double worstPolished = 0, worstPolishedRatio = 0;
  for (int r : {60, 120, 240, 360, 472}) {
    const Eigen::VectorXd qRef = qReference.row(r).transpose();
    const Eigen::Index f = mechanics::frameRange(j.markers, j.reference.time[r], j.reference.time[r]).first;
    d.q = qRef;
    const double costRef = mechanics::calcIKCost(*j.model, d, j.problem, j.markers, f);
    d.q = qRef;
    const mechanics::FrameStatus st = mechanics::solveIKFrame(*j.model, d, j.problem, ws, j.markers, f);
    EXPECT_TRUE(st.converged) << r;
    const mechanics::MarkerErrors e = mechanics::calcMarkerErrors(*j.model, d, j.problem, j.markers, f);
    const double diff = std::max(std::abs(e.rms - res.markerErrors.data(r, 1)), std::abs(e.max - res.markerErrors.data(r, 2)));
    std::printf("  frame %3d: OpenSim cost %.8e, polished %.8e (ratio %.7f, %d iterations); marker RMS / max polished %.8f / "
                "%.8f, trial %.8f / %.8f m\n", r, costRef, st.cost, st.cost / costRef, st.iterations, e.rms, e.max,
                res.markerErrors.data(r, 1), res.markerErrors.data(r, 2));
    worstPolished = std::max(worstPolished, diff);
    worstPolishedRatio = std::max(worstPolishedRatio, st.cost / costRef);
  }
  std::printf("  OpenSim's answer polished vs the trial from the default pose: marker RMS and max to %.3g m, cost ratio <= %.7f\n",
              worstPolished, worstPolishedRatio);
  MYOKNEE_FIGURE("polished_vs_trial_m", worstPolished);
  EXPECT_LT(worstPolished, 1e-9);
  EXPECT_LT(worstPolishedRatio, 1.0);
}

TEST(InverseKinematicsReference, JamWalkingMarkerJacobianMatchesFiniteDifferences) {
  MYOKNEE_REQUIRE_DATA("jam-walking/model/lenhart2015.osim");
  JamWalking j = loadJamWalking(false);
  model::Data d(*j.model);
  const Eigen::VectorXd q0 = mechanics::coordinatesFromTable(*j.model, j.reference).row(100).transpose();
  d.q = q0;
  mechanics::calcPositionKinematics(*j.model, d);
  mechanics::calcMarkerJacobian(*j.model, d);
  const Eigen::MatrixXd J = d.markerJacobian;
  double worst = 0;
  for (int i = 0; i < j.model->numCoordinates(); ++i) {
    Eigen::VectorXd fd(3 * j.model->numMarkers());
    const double h = 1e-6;
    for (int sgn : {1, -1}) {
      d.q = q0;
      d.q[i] += sgn * h;
      mechanics::calcPositionKinematics(*j.model, d);
      mechanics::calcMarkerPositions(*j.model, d);
      for (int m = 0; m < j.model->numMarkers(); ++m)
        for (int a = 0; a < 3; ++a) fd[3 * m + a] = (sgn == 1 ? 0.0 : fd[3 * m + a]) + sgn * d.markers_G[m][a] / (2 * h);
    }
    const double err = (fd - J.col(i)).lpNorm<Eigen::Infinity>();
    if (err > 1e-6) std::printf("  %s: |J - FD| = %.3g\n", j.model->coordinates()[i].name.c_str(), err);
    worst = std::max(worst, err);
  }
  std::printf("lenhart2015 marker Jacobian vs central differences: max |diff| = %.3g\n", worst);
  EXPECT_LT(worst, 2e-9);  // achieved 2.7e-10
}

TEST(InverseKinematicsReference, PsOurIKAgainstOpenSimKinematics) {
  MYOKNEE_REQUIRE_DATA("ps/models/GC5.osim");
  MYOKNEE_REQUIRE_DATA("ps/trc/PS_ngait_og_ss1.trc");
  MYOKNEE_REQUIRE_DATA("ps/ik/PS_ngait_og_ss1_kinematics.mot");
  auto m = model::compile(io::readOsim(test::dataPath("ps/models/GC5.osim")));
  const io::MarkerTable mk = io::readTrc(test::dataPath("ps/trc/PS_ngait_og_ss1.trc"));
  const io::Table ref = io::readSto(test::dataPath("ps/ik/PS_ngait_og_ss1_kinematics.mot"));
  // No IK setup comes with these data: every model marker found in the trc, weight 1.
  const IKProblem p = mechanics::makeIKProblem(*m, mk, nullptr);
  const auto t0 = std::chrono::steady_clock::now();
  const auto res = mechanics::runInverseKinematics(*m, mk, p, ref.time.front(), ref.time.back());
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(res.coordinates.rows(), ref.rows());
  int notConverged = 0;
  double worstExcess = -1e9;
  model::Data d(*m);
  const Eigen::MatrixXd qReference = mechanics::coordinatesFromTable(*m, ref);
  for (Eigen::Index r = 0; r < ref.rows(); ++r) {
    notConverged += !res.status[r].converged;
    d.q = qReference.row(r).transpose();
    const Eigen::Index f = mechanics::frameRange(mk, ref.time[r], ref.time[r]).first;
    const double costRef = mechanics::calcIKCost(*m, d, p, mk, f);
    worstExcess = std::max(worstExcess, (res.status[r].cost - costRef) / costRef);
  }
  std::printf("ps ss1: %zu markers, %ld frames in %.1f ms (%.2f ms/frame), %d not converged; worst (ours - ref)/ref cost %.4f\n",
              p.markers.size(), static_cast<long>(ref.rows()), ms, ms / ref.rows(), notConverged, worstExcess);
  std::printf("RMS difference per coordinate, ours vs OpenSim (deg or m):\n");
  const Eigen::MatrixXd qOurs = mechanics::coordinatesFromTable(*m, res.coordinates);
  const Eigen::MatrixXd qOpenSim = mechanics::coordinatesFromTable(*m, ref);
  for (int i = 0; i < m->numCoordinates(); ++i) {
    const auto& c = m->coordinates()[i];
    const int col = ref.column(c.name);
    if (col < 0) continue;
    double s = 0;
    for (Eigen::Index r = 0; r < ref.rows(); ++r) {
      const double a = qOurs(r, i);
      const double b = qOpenSim(r, i);
      s += std::pow((a - b) * degreesOrMetres(c), 2);
    }
    std::printf("  %-20s %.4f\n", c.name.c_str(), std::sqrt(s / ref.rows()));
  }
  EXPECT_EQ(notConverged, 0);
  // Unknown weights and tasks behind the reference: only require that our optimum is below the
  // reference coordinates' cost under our own (unit-weight) cost; it is at every frame by at least
  // 5.8 %.
  MYOKNEE_FIGURE("worst_cost_excess", worstExcess);
  EXPECT_LT(worstExcess, -0.03);
}
