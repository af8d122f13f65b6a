// COMAK's problem (solve/comak_problem.h) on the demo leg's 12-DoF knee, made in code (no data
// files): which muscles and reserves are optimised, the rows and their kinds, the per-muscle cost
// and activation dynamics attached by name, and the settings it refuses.
#include "myoknee/demo/demo_knee.h"
#include "myoknee/demo/demo_model.h"
#include "myoknee/error.h"
#include "myoknee/mechanics/trial.h"
#include "myoknee/model/model.h"
#include "myoknee/solve/comak_problem.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>

using namespace myoknee;
using solve::detail::buildComakProblem;
using solve::detail::ComakProblem;

namespace {

/// The demo knee with muscle 1 not applying force and two more actuators: one on the primary
/// knee_angle_r (a row) and one on pelvis_tilt (not a row).
std::unique_ptr<const model::Model> kneeWithExtraActuators() {
  model::ModelSpec spec = demo::makeDemoKneeLegSpec();
  spec.muscles[1].appliesForce = false;
  model::CoordinateActuatorSpec knee, pelvis;
  knee.name = "reserve_knee_angle_r";
  knee.coordinate = "knee_angle_r";
  knee.optimalForce = 50;
  pelvis.name = "residual_pelvis_tilt";
  pelvis.coordinate = "pelvis_tilt";
  spec.actuators.push_back(knee);
  spec.actuators.push_back(pelvis);
  return model::compile(spec);
}

/// The InputError `f` throws must name `expected`.
template <class F>
void expectInputErrorNaming(F f, const std::string& expected) {
  try {
    f();
    ADD_FAILURE() << "no InputError; expected one naming " << expected;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(ComakProblem, OptimisesTheForceApplyingMusclesAndTheReservesOnItsRows) {
  const auto m = kneeWithExtraActuators();
  const mechanics::Trial trial;
  const solve::ComakSettings s = demo::demoKneeComakSettings(*m);
  const ComakProblem p = buildComakProblem(*m, trial, s);
  // Muscles: every one but muscle 1, in model order, by id.
  ASSERT_EQ(p.nm(), m->numMuscles() - 1);
  for (int j = 0; j < p.nm(); ++j) {
    EXPECT_EQ(p.muscle(j).value, j < 1 ? j : j + 1);
    EXPECT_TRUE(m->muscle(p.muscle(j)).appliesForce);
    EXPECT_EQ(p.volume[j], 1.0);  // the demo's cost is Σa² (volumeWeighted off)
  }
  // Rows: primary then secondary, as the settings list them; kinds from the coordinates.
  ASSERT_EQ(p.primary.size(), s.primary.size());
  ASSERT_EQ(p.secondary.size(), s.secondary.size());
  ASSERT_EQ(p.rows.size(), p.primary.size() + p.secondary.size());
  for (size_t i = 0; i < p.rows.size(); ++i) {
    const std::string expected = i < s.primary.size() ? s.primary[i] : s.secondary[i - s.primary.size()].name;
    EXPECT_EQ(m->coordinate(p.rows[i]).name, expected);
    EXPECT_EQ(p.translationalRow[i] != 0, m->coordinate(p.rows[i]).motionType == model::MotionType::Translational) << expected;
  }
  // Reserves: every actuator on a row (the demo's on the primary and secondary coordinates and the
  // added knee one), in model order, each with its row; not the pelvis residual.
  std::vector<int> onRows;
  for (int a = 0; a < m->numActuators(); ++a)
    if (std::find(p.rows.begin(), p.rows.end(), m->actuator(model::ActuatorId{a}).coordinate) != p.rows.end()) onRows.push_back(a);
  ASSERT_EQ(p.nr(), static_cast<int>(onRows.size()));
  ASSERT_GE(p.nr(), 12);
  ASSERT_LT(p.nr(), m->numActuators());
  for (int k = 0; k < p.nr(); ++k) {
    const model::CoordinateActuator& a = m->actuator(p.reserve(k));
    EXPECT_EQ(p.reserve(k).value, onRows[static_cast<size_t>(k)]);
    EXPECT_NE(a.name, "residual_pelvis_tilt");
    EXPECT_EQ(p.rows[static_cast<size_t>(p.reserveRow[static_cast<size_t>(k)])], a.coordinate) << a.name;
  }
  EXPECT_EQ(p.variables(), p.nm() + p.nr() + p.ns());
  // The secondary coordinates' trust region and range.
  for (int i = 0; i < p.ns(); ++i) {
    EXPECT_EQ(p.maxChange[i], s.secondary[static_cast<size_t>(i)].maxChange);
    EXPECT_EQ(p.lowerQ[i], m->coordinate(p.secondary[static_cast<size_t>(i)]).rangeMin);
    EXPECT_EQ(p.upperQ[i], m->coordinate(p.secondary[static_cast<size_t>(i)]).rangeMax);
  }
}

TEST(ComakProblem, VolumeWeightsCostParametersAndActivationDynamicsByName) {
  const auto m = kneeWithExtraActuators();
  const mechanics::Trial trial;
  solve::ComakSettings s = demo::demoKneeComakSettings(*m);
  s.volumeWeighted = true;
  const std::string named = m->muscles()[2].name;
  s.muscleParameters.push_back({named, nullptr, nullptr, nullptr, nullptr});
  s.activationDynamics.enabled = true;
  s.activationDynamics.muscles.push_back({named, -0.3, -0.2, -2.0});
  const ComakProblem p = buildComakProblem(*m, trial, s);
  // V̂ = Fmax·l0 over the largest of the optimised muscles.
  double largest = 0;
  for (int j = 0; j < p.nm(); ++j) {
    const auto& mp = m->muscle(p.muscle(j)).parameters;
    largest = std::max(largest, mp.maxIsometricForce * mp.optimalFibreLength);
  }
  EXPECT_EQ(p.volume.maxCoeff(), 1.0);
  for (int j = 0; j < p.nm(); ++j) {
    const auto& mp = m->muscle(p.muscle(j)).parameters;
    EXPECT_DOUBLE_EQ(p.volume[j], mp.maxIsometricForce * mp.optimalFibreLength / largest);
  }
  // Muscle 2 of the model is position 1 of the optimised ones (muscle 1 applies no force).
  ASSERT_EQ(p.muscle(1).value, 2);
  ASSERT_EQ(p.filters.size(), static_cast<size_t>(p.nm()));
  for (int j = 0; j < p.nm(); ++j) {
    const bool isNamed = j == 1;
    EXPECT_EQ(p.parameters[static_cast<size_t>(j)] != nullptr, isNamed) << j;
    EXPECT_EQ(p.shapeFactor[j], isNamed ? -2.0 : s.activationDynamics.shapeFactor) << j;
    EXPECT_FALSE(p.filters[static_cast<size_t>(j)].clampExcitation);
  }
  const muscle::ActivationFilter common = muscle::makeActivationFilter(-0.5, -0.5, "test"),
                                 own = muscle::makeActivationFilter(-0.3, -0.2, "test");
  EXPECT_EQ(p.filters[0].alpha, common.alpha);
  EXPECT_EQ(p.filters[1].alpha, own.alpha);
  EXPECT_NE(own.alpha, common.alpha);
}

TEST(ComakProblem, BadSettingsAreInputErrorsNamingWhatIsWrong) {
  const auto m = kneeWithExtraActuators();
  const mechanics::Trial trial;
  const solve::ComakSettings good = demo::demoKneeComakSettings(*m);
  auto build = [&](const solve::ComakSettings& s) { return [&m, &trial, s] { (void)buildComakProblem(*m, trial, s); }; };
  solve::ComakSettings s = good;
  s.primary.push_back(s.secondary[0].name);  // listed twice
  expectInputErrorNaming(build(s), "coordinate " + good.secondary[0].name);
  s = good;
  s.secondary[3].maxChange = 0;
  expectInputErrorNaming(build(s), "max_change > 0");
  s = good;
  s.primary.push_back("no_such_coordinate");
  expectInputErrorNaming(build(s), "no_such_coordinate");
  s = good;
  s.muscleParameters.push_back({"no_such_muscle", nullptr, nullptr, nullptr, nullptr});
  expectInputErrorNaming(build(s), "COMAKCostFunctionParameter no_such_muscle");
  s = good;
  s.muscleParameters.push_back({m->muscles()[1].name, nullptr, nullptr, nullptr, nullptr});  // applies no force
  expectInputErrorNaming(build(s), "COMAKCostFunctionParameter " + m->muscles()[1].name);
  s = good;
  s.activationDynamics.enabled = true;
  s.activationDynamics.muscles.push_back({"no_such_muscle", -0.5, -0.5, -1});
  expectInputErrorNaming(build(s), "activation dynamics of no_such_muscle");
  s = good;
  s.emgWeight = 1;
  expectInputErrorNaming(build(s), "EMG weight");
  // A model without the 12-DoF knee and no secondary coordinates given.
  model::ModelSpec legSpec = demo::makeDemoLegSpec();
  demo::addDemoMuscles(legSpec);
  const auto leg = model::compile(legSpec);
  solve::ComakSettings none;
  none.primary = {"knee_angle_r"};
  EXPECT_TRUE(solve::comakDefaultSecondary(*leg).empty());
  expectInputErrorNaming([&] { (void)buildComakProblem(*leg, trial, none); }, "secondary knee coordinates");
}

TEST(ComakProblem, DefaultSecondaryAreTheKneeAndPatellaCoordinatesTheModelHas) {
  const auto m = model::compile(demo::makeDemoKneeLegSpec());
  std::vector<std::string> defaults = solve::comakDefaultSecondary(*m), demo = demo::demoKneeSecondary();
  std::sort(defaults.begin(), defaults.end());
  std::sort(demo.begin(), demo.end());
  EXPECT_EQ(defaults, demo);
  EXPECT_EQ(defaults.size(), 11u);
}
