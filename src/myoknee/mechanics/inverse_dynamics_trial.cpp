#include "myoknee/mechanics/inverse_dynamics_trial.h"

namespace myoknee::mechanics {

Table runInverseDynamicsTrial(const Model& model, const Table& coordinates, const ExternalLoadSet* loads,
                              const TrialSettings& settings) {
  TrialSettings s = settings;
  s.inverseDynamics = true;
  s.musclePaths = false;
  return inverseDynamicsTable(model, prepareTrial(model, coordinates, loads, nullptr, s));
}

}  // namespace myoknee::mechanics
