// The contact stage of the model: every Smith2018ArticularContactForce pair evaluated at the
// bodies' current poses, with the forces on both bodies and the 6×6 stiffness per pair.
#pragma once

#include "myoknee/model/data.h"
#include "myoknee/tissue/articular_contact.h"

namespace myoknee::tissue {

/// Pose of the casting mesh frame in the target mesh frame (X_TC) at data.state (realized to
/// Position).
Eigen::Isometry3d calcContactPose(const model::Model& model, const model::Data& data, int pair);

/// Evaluates pair `pair` (index into model.contacts()) at data.state, which must be realized to
/// Position. Writes data.contactX_TC[pair], data.contacts[pair] (per-triangle depth, pressure,
/// energy; total and regional resultants in the casting mesh frame; with options.stiffness the
/// 6×6 stiffness ∂(moment, force)/∂(δθ, δp) of the casting resultant under X_TC ← X_TC·exp(δ),
/// see articular_contact.h) and data.contactOnCasting_G / contactOnTarget_G[pair] (spatial
/// forces at each body's origin, in ground; they sum to zero about any point).
void calcContactPair(const model::Model& model, model::Data& data, int pair, const ContactOptions& options = {});

/// calcContactPair for every pair.
void calcContacts(const model::Model& model, model::Data& data, const ContactOptions& options = {});

/// Adds the contact spatial forces of the last calcContacts to `bodyForces` (Simbody body order).
void addInContactForces(const model::Model& model, const model::Data& data,
                        SimTK::Vector_<SimTK::SpatialVec>& bodyForces);

}  // namespace myoknee::tissue
