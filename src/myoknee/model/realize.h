// Putting a Data's coordinates into its Simbody state: the step every stage starts from.
#pragma once

#include "myoknee/model/data.h"

#include <Eigen/Core>

namespace myoknee::model {

/// Sets every coupler-dependent coordinate of q from its independent coordinate
/// (q_dep = scale · f(q_indep)). Writes q only.
void applyCouplers(const Model& model, Eigen::Ref<Eigen::VectorXd> q);

/// Copies data.q into the state and realizes Position. Writes data.state.
void calcPositionKinematics(const Model& model, Data& data);

/// Copies data.q and data.qdot into the state and realizes Velocity. Writes data.state.
void calcVelocityKinematics(const Model& model, Data& data);

}  // namespace myoknee::model
