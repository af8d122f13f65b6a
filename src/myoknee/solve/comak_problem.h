// Internal to solve/comak*: what COMAK holds fixed over a trial — the coordinate classes (primary,
// secondary, the residual's rows), the optimised muscles and reserves, their cost weights and
// bounds, activation dynamics per muscle — built and checked once, before the first frame.
#pragma once

#include "myoknee/mechanics/trial.h"
#include "myoknee/model/ids.h"
#include "myoknee/model/model.h"
#include "myoknee/muscle/activation.h"
#include "myoknee/solve/comak.h"

#include <Eigen/Core>

#include <vector>

namespace myoknee::solve::detail {

/// What is fixed over the trial: the coordinate classes, the optimised actuators and their cost.
/// Per-muscle vectors are indexed by the muscle's position in `muscles` (not its model id).
struct ComakProblem {
  std::vector<model::CoordinateId> primary, secondary, rows;  ///< rows: primary then secondary
  std::vector<char> translationalRow;                         ///< per row: a translation (N) or a rotation (N·m)
  std::vector<model::MuscleId> muscles;                       ///< the force-applying muscles
  std::vector<model::ActuatorId> reserves;                    ///< CoordinateActuators on a row's coordinate
  std::vector<int> reserveRow;                                ///< per reserve: its row (index into rows)
  Eigen::VectorXd volume;          ///< V̂ per optimised muscle
  Eigen::VectorXd maxChange;       ///< per secondary coordinate
  Eigen::VectorXd lowerQ, upperQ;  ///< the secondary coordinates' ranges
  std::vector<const ComakMuscleParameters*> parameters;  ///< per optimised muscle (null: defaults)
  std::vector<muscle::ActivationFilter> filters;  ///< per optimised muscle (activation dynamics)
  Eigen::VectorXd shapeFactor;                    ///< per optimised muscle (activation dynamics)
  std::vector<int> rowU;                          ///< Simbody u index of each row
  model::MuscleId muscle(int j) const { return muscles[static_cast<size_t>(j)]; }      ///< j: position in muscles
  model::ActuatorId reserve(int k) const { return reserves[static_cast<size_t>(k)]; }  ///< k: position in reserves
  int nm() const { return static_cast<int>(muscles.size()); }
  int nr() const { return static_cast<int>(reserves.size()); }
  int ns() const { return static_cast<int>(secondary.size()); }
  int variables() const { return nm() + nr() + ns(); }
};

/// The problem `settings` poses on `model` for `trial`: classifies the coordinates, selects every
/// force-applying muscle and the reserves on the primary and secondary coordinates, and attaches
/// the per-muscle cost parameters and activation dynamics by name. Throws InputError in the cases
/// solveComak lists (solve/comak.h).
ComakProblem buildComakProblem(const model::Model& model, const mechanics::Trial& trial, const ComakSettings& settings);

}  // namespace myoknee::solve::detail
