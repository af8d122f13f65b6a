// Inverse dynamics: the generalized forces that produce the given accelerations, as OpenSim's
// InverseDynamicsTool computes them (constraints ignored; gravity, external loads and the
// model's non-excluded passive forces applied).
#pragma once

#include "myoknee/model/data.h"

#include <vector>

namespace myoknee::mechanics {

using model::Data;
using model::Model;

/// A load on a body at one instant, in ground: force applied at a point fixed on the body,
/// plus a free torque.
struct BodyLoad {
  model::BodyId body;
  SimTK::Vec3 p_BP{0};     ///< application point in the body frame
  SimTK::Vec3 force_G{0};
  SimTK::Vec3 torque_G{0};
};

/// Which model forces take part (OpenSim's forces_to_exclude).
struct InverseDynamicsOptions {
  bool gravity = true;
  bool springs = true;    ///< SpringGeneralizedForce
  bool ligaments = true;  ///< Blankevoort1991Ligament on its (wrapped) path
  /// Smith2018ArticularContactForce at the prescribed poses (the pairs the model was compiled
  /// with; none when compiled without contact).
  bool contacts = true;
};

/// τ = M(q) q̈ + C(q, q̇) − τ_gravity − τ_springs − τ_ligaments − τ_contact − Jᵀ F_external, from data.q,
/// data.qdot, data.qddot (coordinate order) and the given loads. Writes data.state (realized to
/// Velocity), data.bodyForces, data.mobilityForces, data.pathState, data.residual, data.tau and,
/// with contacts, what tissue::calcContacts writes.
void calcInverseDynamics(const Model& model, Data& data, const std::vector<BodyLoad>& loads,
                         const InverseDynamicsOptions& options = {});

}  // namespace myoknee::mechanics
