#include "myoknee/study/variant_solvers.h"

#include "myoknee/bounds.h"
#include "myoknee/error.h"
#include "myoknee/mechanics/trial.h"
#include "myoknee/model/knee_side.h"
#include "myoknee/solve/comak_tables.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>

namespace myoknee::study {

namespace {

using io::makeTable;

/// "name" or "name:max_change" (a COMAK secondary coordinate, max_change in rad or m).
solve::ComakSecondaryCoordinate parseSecondary(const std::string& text) {
  const auto colon = text.find(':');
  solve::ComakSecondaryCoordinate c;
  c.name = text.substr(0, colon);
  if (colon != std::string::npos) {
    const std::string value = text.substr(colon + 1);
    const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), c.maxChange);
    if (ec != std::errc() || end != value.data() + value.size() || !(c.maxChange > 0))
      throw InputError(fmt::format("secondary coordinate '{}': expected name or name:max_change (a change > 0 in rad or m)", text));
  }
  if (c.name.empty()) throw InputError(fmt::format("secondary coordinate '{}': expected name or name:max_change", text));
  return c;
}

std::vector<std::string> muscleNames(const model::Model& model) {
  std::vector<std::string> names;
  for (const auto& m : model.muscles()) names.push_back(m.name);
  return names;
}

}  // namespace

int SolverRun::unconverged() const {
  int n = 0;
  for (const auto& f : frames) n += f.status == solve::SolveStatus::Converged ? 0 : 1;
  return n;
}

solve::StaticOptimizationSettings staticOptimizationSettings(const VariantSpec& variant, double start, double end) {
  solve::StaticOptimizationSettings s;
  s.trial.lowpassCutoff = variant.lowpass;
  s.trial.startTime = start;
  s.trial.endTime = end;
  s.convention = variant.convention == "tendon" || variant.muscleModel == "seed" ? solve::MuscleForceConvention::TendonForce
                                                                                : solve::MuscleForceConvention::FibreForceOpenSim33;
  s.volumeWeighted = variant.volumeWeighted;
  s.warmStart = variant.warmStart;
  return s;
}

solve::EmgAssistedSettings emgAssistedSettings(const VariantSpec& variant, double start, double end,
                                               const io::CeinmsSubject* calibrated) {
  solve::EmgAssistedSettings s;
  s.mode = variant.mode == "hybrid" ? solve::EmgAssistedMode::Hybrid : solve::EmgAssistedMode::Assisted;
  s.weights = {variant.alpha, variant.beta, variant.gamma};
  s.coordinates = variant.coordinates;
  s.secondaryCoordinates = variant.secondaryCoordinates;
  s.secondaryDriver = variant.secondaryDriver;
  s.trial.lowpassCutoff = variant.lowpass;
  s.trial.startTime = start;
  s.trial.endTime = end;
  s.trial.electromechanicalDelay = variant.electromechanicalDelay;
  if (variant.maxIterations > 0) s.solver.maxIterations = variant.maxIterations;
  if (variant.muscleModel == "seed") s.muscleForce = solve::EmgAssistedMuscleForce::RigidTendon;
  s.activationDynamics = variant.activationDynamics;
  s.c1 = variant.c1, s.c2 = variant.c2, s.shapeFactor = variant.shapeFactor;
  if (variant.calibrated) {
    if (!calibrated) throw InputError("variant " + variant.name + ": a calibrated variant needs the subject's calibrated muscles");
    s.calibratedSubject = *calibrated;
  }
  return s;
}

ComakRunSettings comakRunSettings(const VariantSpec& variant, const solve::ComakToolRun* tool, double start, double end,
                                  const io::CeinmsSubject* calibrated) {
  // The settings file's values, then the variant's attributes as written over them.
  const auto given = [&](const char* attribute) { return !tool || variant.written(attribute); };
  ComakRunSettings out;
  mechanics::TrialSettings& ts = out.trial;
  ts.lowpassCutoff = given("lowpass") ? variant.lowpass : tool->lowpassCutoff;
  ts.startTime = start;
  ts.endTime = end;
  const double step = given("step") ? variant.comakStep : std::max(tool->timeStep, 0.0);
  if (step > 0) {
    // Bounded before any frame is allocated (bounds.h), naming where the step was written.
    const auto where = variant.settings.find("step");
    const std::string what = !given("step")                                           ? "time_step in " + variant.comakSettings
                             : where == variant.settings.end() || where->second == "flag" ? std::string("--step")
                                                                                          : "variant " + variant.name + ": step";
    ts.times = boundedStepTimes(start, end, step, what);
  }
  ts.inverseDynamics = ts.musclePaths = false;
  ts.electromechanicalDelay = variant.electromechanicalDelay;

  solve::ComakSettings& s = out.solver;
  s = tool ? tool->solver : solve::ComakSettings{};
  if (!variant.side.empty()) s.side = model::parseKneeSide(variant.side, "variant " + variant.name + " side");
  if (given("coordinates")) s.primary = variant.coordinates;
  if (variant.written("secondary_coordinates")) {
    s.secondary.clear();
    for (const auto& c : variant.secondaryCoordinates) s.secondary.push_back(parseSecondary(c));
  }
  s.emgWeight = variant.emgWeight;                            // the reader took is_emg_assisted into account
  s.volumeWeighted = variant.volumeWeighted;
  s.activationDynamics.enabled = variant.activationDynamics;  // and use_activation_dynamics
  if (given("c1")) s.activationDynamics.c1 = variant.c1;
  if (given("c2")) s.activationDynamics.c2 = variant.c2;
  if (given("shape_factor")) s.activationDynamics.shapeFactor = variant.shapeFactor;
  if (variant.calibrated && variant.activationDynamics) {
    if (!calibrated) throw InputError("variant " + variant.name + ": a calibrated variant needs the subject's calibrated muscles");
    for (const io::CeinmsMtuSpec& m : calibrated->mtus) s.activationDynamics.muscles.push_back({m.name, m.c1, m.c2, m.shapeFactor});
  }
  if (given("muscle_force"))
    s.muscleForce = variant.muscleForce == "rigid_tendon" ? solve::ComakMuscleForce::RigidTendon : solve::ComakMuscleForce::MaxIsometric;
  s.passiveMuscleForce = variant.passiveMuscleForce;
  if (variant.muscleModel == "seed") s.muscleForce = solve::ComakMuscleForce::RigidTendon, s.passiveMuscleForce = false;
  if (variant.contactEnergyWeight) s.contactEnergyWeight = *variant.contactEnergyWeight;
  if (variant.reserveWeight) s.reserveWeight = *variant.reserveWeight;
  if (variant.udotTolerance) s.udotTolerance = *variant.udotTolerance;
  if (variant.settle) s.settle = *variant.settle;
  if (variant.lineSearch) s.lineSearch = *variant.lineSearch;
  if (variant.maxIterations > 0) s.maxIterations = variant.maxIterations;
  return out;
}

SolverRun runStaticOptimizationVariant(const SolverInputs& in, const VariantSpec& variant) {
  auto r = std::make_shared<const solve::StaticOptimizationResult>(
      solve::runStaticOptimizationTrial(*in.model, *in.coordinates, in.loads, staticOptimizationSettings(variant, in.start, in.end)));
  SolverRun out;
  for (const auto& f : r->frames) out.frames.push_back({f.time, solve::solveStatus(f.status), f.iterations});
  out.excitation = r->activation;
  out.muscleMoment = r->muscleMoment;
  out.momentTarget = r->momentTarget;
  out.muscleForces = r->force;
  out.tables.emplace_back("solution_activations.sto", r->activation);
  out.tables.emplace_back("solution_forces.sto", r->force);
  out.staticOptimization = std::move(r);
  return out;
}

SolverRun runEmgAssistedVariant(const SolverInputs& in, const VariantSpec& variant) {
  if (!in.excitations) throw InputError("variant " + variant.name + ": the EMG-assisted solver needs the trial's EMG");
  const solve::EmgAssistedSettings s = emgAssistedSettings(variant, in.start, in.end, in.calibrated);
  auto r = std::make_shared<const solve::EmgAssistedResult>(
      solve::runEmgAssistedTrial(*in.model, *in.coordinates, in.loads, *in.excitations, s));
  SolverRun out;
  out.warnings = r->warnings;
  for (const auto& f : r->frames) out.frames.push_back({f.time, f.report.status, f.report.iterations});
  out.excitation = r->excitation;
  out.muscleMoment = r->torque;
  out.momentTarget = r->inverseDynamics;
  // A joint reaction takes every muscle: those not solved carry no force.
  out.muscleForces = makeTable("EMG-assisted muscle forces (muscles not solved: 0)", muscleNames(*in.model), r->force.time);
  for (size_t c = 0; c < r->muscles.size(); ++c)
    out.muscleForces.data.col(out.muscleForces.requireColumn(r->muscles[c])) = r->force.data.col(static_cast<Eigen::Index>(c));
  out.tables.emplace_back("solution_excitations.sto", r->excitation);
  out.tables.emplace_back("solution_activations.sto", r->activation);
  out.tables.emplace_back("solution_forces.sto", out.muscleForces);
  out.emgAssisted = std::move(r);
  return out;
}

SolverRun runComakVariant(const SolverInputs& in, const VariantSpec& variant) {
  const ComakRunSettings rs = comakRunSettings(variant, in.comakTool, in.start, in.end, in.calibrated);
  const bool withEmg = variant.emgWeight > 0;
  if (withEmg && !in.excitations) throw InputError("variant " + variant.name + ": emg_weight > 0 needs the trial's EMG");
  const mechanics::Trial trial = mechanics::prepareTrial(*in.model, *in.coordinates, in.loads, withEmg ? in.excitations : nullptr, rs.trial);
  auto r = std::make_shared<const solve::ComakResult>(solve::solveComak(*in.model, trial, rs.solver, in.comakProgress));
  SolverRun out;
  out.warnings = trial.warnings;
  out.warnings.insert(out.warnings.end(), r->warnings.begin(), r->warnings.end());
  for (const auto& f : r->frames) out.frames.push_back({f.time, f.status, f.iterations});
  std::vector<std::string> names;
  for (model::MuscleId j : r->muscles) names.push_back(in.model->muscle(j).name);
  for (model::ActuatorId k : r->reserves) names.push_back(in.model->actuator(k).name);
  io::Table act = makeTable("COMAK activations", names, r->time), force = makeTable("COMAK forces", names, r->time);
  act.data = r->activation;
  force.data = r->force;
  out.excitation = act;
  if (rs.solver.activationDynamics.enabled) {
    // The excitations are the unknowns, scored against the EMG; the activations follow by the filter.
    const std::vector<std::string> muscles(names.begin(), names.begin() + static_cast<std::ptrdiff_t>(r->muscles.size()));
    out.excitation = makeTable("COMAK excitations", muscles, r->time);
    out.excitation.data = r->excitation;
    out.tables.emplace_back("solution_excitations.sto", out.excitation);
  }
  out.tables.emplace_back("solution_activations.sto", act);
  out.tables.emplace_back("solution_forces.sto", force);
  out.tables.emplace_back("solution_kinematics.sto", solve::comakValuesTable(*in.model, *r));
  out.comak = std::move(r);
  return out;
}

SolverRun runVariantSolver(const SolverInputs& in, const VariantSpec& variant) {
  switch (variant.solver) {
    case Solver::StaticOptimization: return runStaticOptimizationVariant(in, variant);
    case Solver::EmgAssisted: return runEmgAssistedVariant(in, variant);
    case Solver::Comak: return runComakVariant(in, variant);
  }
  throw std::logic_error("runVariantSolver: unknown solver");
}

}  // namespace myoknee::study
