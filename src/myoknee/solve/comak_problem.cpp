#include "myoknee/solve/comak_problem.h"

#include "myoknee/error.h"
#include "myoknee/model/knee_side.h"

#include <fmt/format.h>

#include <algorithm>
#include <set>

namespace myoknee::solve {

namespace {

using model::CoordinateId;

/// COMAK's default secondary coordinates (names without their side) and max_change.
const ComakSecondaryCoordinate kDefaultSecondary[] = {
    {"knee_add", 0.01}, {"knee_rot", 0.01}, {"knee_tx", 0.05},  {"knee_ty", 0.05},
    {"knee_tz", 0.05},  {"pf_flex", 0.01},  {"pf_rot", 0.01},   {"pf_tilt", 0.01},
    {"pf_tx", 0.005},   {"pf_ty", 0.005},   {"pf_tz", 0.005}};

/// The defaults on `side` that `model` has.
std::vector<ComakSecondaryCoordinate> defaultSecondaryOn(const model::Model& model, model::KneeSide side) {
  std::vector<ComakSecondaryCoordinate> out;
  for (const auto& d : kDefaultSecondary)
    if (model.findCoordinate(model::onSide(d.name, side))) out.push_back({model::onSide(d.name, side), d.maxChange});
  return out;
}

/// The classes of the coordinates, checked (each at most once; primary and secondary free).
void classifyCoordinates(const model::Model& model, const ComakSettings& s, detail::ComakProblem& p) {
  const std::string where = "COMAK settings";
  std::set<int> seen;
  const auto take = [&](const std::string& name, const char* kind) {
    const CoordinateId c = model.requireCoordinate(name, where);
    const model::Coordinate& coord = model.coordinate(c);
    if (!seen.insert(c.value).second)
      throw InputError(inputMessage(where, std::string(kind) + " coordinate " + name, "a coordinate listed only once"));
    if (coord.locked || coord.dependent)
      throw InputError(inputMessage(where, std::string(kind) + " coordinate " + name,
                                    "a free coordinate of model " + model.name() + " (it is locked or coupler-dependent)"));
    return c;
  };
  // The defaults' side: the settings', else the model's 12-DoF knee (only looked up when needed).
  const auto side = [&] { return s.side ? *s.side : model::twelveDofKneeSide(model); };
  const std::vector<std::string> primary = s.primary.empty() ? model::comakDefaultPrimary(side()) : s.primary;
  for (const auto& n : primary) p.primary.push_back(take(n, "primary"));
  std::vector<ComakSecondaryCoordinate> secondary = s.secondary;
  if (secondary.empty()) {
    const model::KneeSide k = side();
    secondary = defaultSecondaryOn(model, k);
    if (secondary.empty())
      throw InputError(inputMessage(model.spec().file, "JointSet",
                                    fmt::format("secondary knee coordinates (knee_add_{0}, …, pf_tz_{0} of joints knee_{0} and pf_{0}): "
                                                "model '{1}' has none, so COMAK has nothing to solve for; list them in the settings",
                                                model::sideSuffix(k), model.name())));
  }
  p.maxChange.resize(static_cast<Eigen::Index>(secondary.size()));
  p.lowerQ.resize(p.maxChange.size());
  p.upperQ.resize(p.maxChange.size());
  for (size_t i = 0; i < secondary.size(); ++i) {
    const CoordinateId c = take(secondary[i].name, "secondary");
    if (!(secondary[i].maxChange > 0))
      throw InputError(inputMessage(where, "secondary coordinate " + secondary[i].name, "max_change > 0"));
    p.secondary.push_back(c);
    p.maxChange[static_cast<Eigen::Index>(i)] = secondary[i].maxChange;
    p.lowerQ[static_cast<Eigen::Index>(i)] = model.coordinate(c).rangeMin;
    p.upperQ[static_cast<Eigen::Index>(i)] = model.coordinate(c).rangeMax;
  }
  p.rows = p.primary;
  p.rows.insert(p.rows.end(), p.secondary.begin(), p.secondary.end());
  for (CoordinateId c : p.rows) {
    p.translationalRow.push_back(model.coordinate(c).motionType == model::MotionType::Translational ? 1 : 0);
    p.rowU.push_back(static_cast<int>(model.coordinate(c).q));
  }
}

/// Every force-applying muscle, with V̂ = Fmax·l0 / the largest (1 when not volume-weighted).
void selectMuscles(const model::Model& model, const ComakSettings& s, detail::ComakProblem& p) {
  double maxVolume = 0;
  for (int j = 0; j < model.numMuscles(); ++j) {
    const model::Muscle& mu = model.muscle(model::MuscleId{j});
    if (!mu.appliesForce) continue;
    p.muscles.push_back(model::MuscleId{j});
    maxVolume = std::max(maxVolume, mu.parameters.maxIsometricForce * mu.parameters.optimalFibreLength);
  }
  p.volume.resize(p.nm());
  for (int j = 0; j < p.nm(); ++j) {
    const model::Muscle& mu = model.muscle(p.muscle(j));
    p.volume[j] = (s.volumeWeighted && maxVolume > 0) ? mu.parameters.maxIsometricForce * mu.parameters.optimalFibreLength / maxVolume : 1.0;
  }
}

/// The positions in p.muscles of the optimised muscles named `name` (a model may repeat a name);
/// InputError naming `what` when there is none.
std::vector<size_t> optimisedMusclesNamed(const model::Model& model, const detail::ComakProblem& p, const std::string& name,
                                          const std::string& what) {
  std::vector<size_t> found;
  for (size_t j = 0; j < p.muscles.size(); ++j)
    if (model.muscle(p.muscles[j]).name == name) found.push_back(j);
  if (found.empty())
    throw InputError(inputMessage("COMAK settings", what, "the name of a force-applying muscle of model " + model.name()));
  return found;
}

/// Each optimised muscle's activation filter and shape: the common values, or its own by name.
void setActivationDynamics(const model::Model& model, const ComakActivationDynamics& ad, detail::ComakProblem& p) {
  p.filters.assign(p.muscles.size(), muscle::makeActivationFilter(ad.c1, ad.c2, "COMAK activation dynamics"));
  p.shapeFactor = Eigen::VectorXd::Constant(p.nm(), ad.shapeFactor);
  for (const ComakMuscleActivation& m : ad.muscles) {
    for (size_t j : optimisedMusclesNamed(model, p, m.muscle, "activation dynamics of " + m.muscle)) {
      p.filters[j] = muscle::makeActivationFilter(m.c1, m.c2, ("COMAK activation dynamics of " + m.muscle).c_str());
      p.shapeFactor[static_cast<Eigen::Index>(j)] = m.shapeFactor;
    }
  }
  for (auto& f : p.filters) f.clampExcitation = false;  // the bounds hold u; a clamp would break the linearity in u
}

}  // namespace

detail::ComakProblem detail::buildComakProblem(const model::Model& model, const mechanics::Trial& trial, const ComakSettings& s) {
  ComakProblem p;
  classifyCoordinates(model, s, p);
  selectMuscles(model, s, p);
  p.parameters.assign(p.muscles.size(), nullptr);
  for (const ComakMuscleParameters& mp : s.muscleParameters)
    for (size_t j : optimisedMusclesNamed(model, p, mp.muscle, "COMAKCostFunctionParameter " + mp.muscle)) p.parameters[j] = &mp;
  // Reserves: the CoordinateActuators on the primary and secondary coordinates.
  for (int a = 0; a < model.numActuators(); ++a) {
    const auto it = std::find(p.rows.begin(), p.rows.end(), model.actuator(model::ActuatorId{a}).coordinate);
    if (it == p.rows.end()) continue;
    p.reserves.push_back(model::ActuatorId{a});
    p.reserveRow.push_back(static_cast<int>(it - p.rows.begin()));
  }
  if (s.activationDynamics.enabled) setActivationDynamics(model, s.activationDynamics, p);
  if (s.emgWeight > 0 && trial.emg.size() == 0)
    throw InputError(inputMessage("COMAK settings", "EMG weight", "EMG in the trial (an excitation table) when the EMG weight is > 0"));
  return p;
}

std::vector<std::string> comakDefaultSecondary(const model::Model& model, std::optional<model::KneeSide> side) {
  if (!side) side = model::findTwelveDofKneeSide(model);
  std::vector<std::string> out;
  if (!side) return out;
  for (const auto& d : defaultSecondaryOn(model, *side)) out.push_back(d.name);
  return out;
}

}  // namespace myoknee::solve
