// Inverse dynamics of a whole trial, as OpenSim's InverseDynamicsTool runs it: the trial stage
// (mechanics/trial.h) without muscle paths, written with OpenSim's column names.
#pragma once

#include "myoknee/mechanics/trial.h"
#include "myoknee/table.h"

namespace myoknee::mechanics {

/// Runs inverse dynamics at the rows OpenSim's tool solves in [startTime, endTime]
/// (signal::outputTimesLikeOpenSim: with filtering, its resampled rows) and returns
/// inverseDynamicsTable(). Throws InputError as prepareTrial does.
Table runInverseDynamicsTrial(const Model& model, const Table& coordinates, const ExternalLoadSet* loads,
                              const TrialSettings& settings);

}  // namespace myoknee::mechanics
