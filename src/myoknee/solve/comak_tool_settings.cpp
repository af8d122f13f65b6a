#include "myoknee/solve/comak_tool_settings.h"

#include "myoknee/error.h"

#include <memory>

namespace myoknee::solve {

namespace {

std::shared_ptr<const model::Function1D> function(const std::optional<model::FunctionSpec>& f) {
  return f ? std::make_shared<const model::Function1D>(*f) : nullptr;
}

}  // namespace

ComakToolRun mapComakToolSettings(const io::ComakToolSettings& s) {
  if (s.replaceForceSet && !s.forceSetFile.empty())
    throw InputError(inputMessage(s.file, "replace_force_set", "false (replacing the model's forces is not supported)"));
  ComakToolRun r;
  r.lowpassCutoff = s.lowpassCutoff;
  r.timeStep = s.timeStep;
  r.reserves = s.replaceForceSet ? std::string() : s.forceSetPath;
  ComakSettings& c = r.solver;
  c.primary = s.primary;
  for (const auto& sc : s.secondary) c.secondary.push_back({sc.coordinate, sc.maxChange});
  c.settle = s.settle;
  c.maxIterations = s.maxIterations;
  c.udotTolerance = s.udotTolerance;
  c.contactEnergyWeight = s.contactEnergyWeight;
  c.reserveWeight = s.nonMuscleActuatorWeight;
  c.muscleForce = s.useMusclePhysiology ? ComakMuscleForce::RigidTendon : ComakMuscleForce::MaxIsometric;
  for (const auto& p : s.costParameters)
    c.muscleParameters.push_back({p.actuator, function(p.weight), function(p.desiredActivation), function(p.lowerBound), function(p.upperBound)});
  c.activationDynamics.enabled = s.useActivationDynamics;
  if (s.activationC1) c.activationDynamics.c1 = *s.activationC1;
  if (s.activationC2) c.activationDynamics.c2 = *s.activationC2;
  if (s.activationShapeFactor) c.activationDynamics.shapeFactor = *s.activationShapeFactor;
  c.emgWeight = s.isEmgAssisted ? 1.0 : 0.0;
  return r;
}

}  // namespace myoknee::solve
