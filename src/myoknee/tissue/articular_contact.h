// Articular contact of one pair of meshes (Smith2018ArticularContactForce semantics): rays from
// the casting triangles into the target mesh, elastic-foundation pressure per casting triangle,
// resultant force and moment (total and per region), and their analytic 6×6 stiffness.
//
// Frames: C is the casting mesh frame, T the target mesh frame; X_TC is the pose of C in T.
// Every result is expressed in C, moments about C's origin (OpenSim JAM reports the casting
// mesh's outputs the same way). The force on the target body is the opposite force at the same
// points (see contactWrenchOnTarget).
#pragma once

#include "myoknee/model/contact_mesh.h"
#include "myoknee/model/contact_state.h"
#include "myoknee/tissue/elastic_foundation.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <string>
#include <vector>

namespace myoknee::tissue {

using model::Matrix6d;
using model::Vector6d;

using model::ContactPairParameters;

using model::ContactPairState;
using model::ContactSummary;

struct ContactOptions {
  bool temporalCoherence = true;  ///< try the cached triangle and its neighbours first
  bool stiffness = false;         ///< fill depthGradient and stiffness
};

/// Evaluates the pair at X_TC. Per casting triangle i: a ray from its centre c_i along −n_i;
/// the hit on the target (Embree, refined in double by Möller–Trumbore) at signed distance d_i is
/// kept when min ≤ d_i ≤ max; p_i from the elastic-foundation law (elastic_foundation.h) with
/// the casting triangle's and the hit target triangle's properties; f_i = −p_i·A_i·n_i at c_i.
/// Stiffness: with x_i = c_i − d_i·n_i the hit point and m_i the hit triangle's normal (both in C),
/// ∂d_i/∂δθ = (x_i × m_i)/(m_i·n_i), ∂d_i/∂δp = m_i/(m_i·n_i), and
/// K = Σ_i (dp/dd)_i·A_i·[c_i × (−n_i); −n_i]·(∂d_i/∂δ)ᵀ (hit triangles held fixed).
/// Writes every field of `state`.
void calcArticularContact(const ContactPairParameters& pair, const model::ContactMesh& casting, const model::ContactMesh& target,
                          const Eigen::Isometry3d& X_TC, const ContactOptions& options, ContactPairState& state);

/// The wrench (moment about T's origin, force; in T) that the pair applies to the target body,
/// from the casting resultant (moment about C's origin, force; in C): the opposite force at the
/// same points.
Vector6d contactWrenchOnTarget(const Eigen::Isometry3d& X_TC, const Eigen::Vector3d& moment_C,
                               const Eigen::Vector3d& force_C);

}  // namespace myoknee::tissue
