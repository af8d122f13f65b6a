// Inverse dynamics of a whole trial, as OpenSim's InverseDynamicsTool runs it: coordinates
// padded, low-pass filtered and spline-fitted (signal/opensim_filter.h), generalized forces at
// each coordinate sample in the time range, written with OpenSim's column names.
#pragma once

#include "myoknee/io/table.h"
#include "myoknee/mechanics/external_loads.h"
#include "myoknee/mechanics/inverse_dynamics.h"

#include <limits>
#include <string>
#include <vector>

namespace myoknee::mechanics {

struct InverseDynamicsTrialSettings {
  double lowpassCutoff = -1;  ///< Hz; negative: no filtering (OpenSim's default)
  double startTime = -std::numeric_limits<double>::infinity();
  double endTime = std::numeric_limits<double>::infinity();
  InverseDynamicsOptions forces;  ///< which model forces take part
};

/// Runs inverse dynamics at the rows OpenSim's tool solves in [startTime, endTime]
/// (signal::outputTimesLikeOpenSim: with filtering, its resampled rows). Output: a
/// version=1 table "Inverse Dynamics Generalized Forces" with columns <coord>_moment for
/// rotational and <coord>_force for other coordinates, N·m and N. Throws InputError when the
/// range holds no sample or lies outside the external loads' data.
io::Table runInverseDynamicsTrial(const Model& model, const io::Table& coordinates, const ExternalLoadSet* loads,
                                  const InverseDynamicsTrialSettings& settings);

}  // namespace myoknee::mechanics
