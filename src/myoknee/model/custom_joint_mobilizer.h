// OpenSim's CustomJoint as a Simbody Custom mobilizer of our own, evaluating the precomputed
// Function1D axis functions directly (Simbody's FunctionBased mobilizer allocates SimTK::Vector
// arguments and derivative index arrays in every call; this one allocates nothing per call).
//
// Kinematics, the same as Simbody's FunctionBased mobilizer that OpenSim uses (F: the joint frame
// on the parent, M: on the child; six axis functions θ_i = f_i(q_{c_i}) of at most one coordinate
// each, or constants):
//   R_FM = Rot(a₁, θ₁) · Rot(a₂, θ₂) · Rot(a₃, θ₃)     (body-fixed sequence)
//   p_FM = Σ_j t_j b_j                                (translations along b_j, in F)
//   ω_FM = Σ_i w_i θ̇_i,  w₁ = a₁, w₂ = R₁ a₂, w₃ = R₁R₂ a₃ (in F);   v_FM = Σ_j b_j ṫ_j
// so the column k of H is Σ_{i: c_i = k} f_i'·[w_i; 0] + Σ_{j: c_j = k} f_j'·[0; b_j], and
// Ḣ u = Σ_i (ẇ_i f_i' + w_i f_i'' u_{c_i}) u_{c_i} (+ the translations' f_j'' u² b_j), q̇ = u.
//
// The rate ẇ_i of a rotated axis (CustomJointBias):
//   Exact:          ẇ_i = (Σ_{l<i} w_l θ̇_l) × w_i, the true time derivative of ω_FM;
//   FunctionBased:  ẇ₂ = ω₍₀₎ × w₂, ẇ₃ = ω₍₋₂₎ × w₃, where ω₍₀₎ is the angular velocity H gives with
//                   only mobility 0 moving and ω₍₋₂₎ with every mobility but 2 (all of them when the
//                   joint has fewer than three): Simbody's FunctionBased mobilizer, which OpenSim
//                   uses. It equals Exact when rotation i is driven by mobility i (hips, pelvis, a
//                   6-DoF knee); where several rotations follow one coordinate (lenhart2015's knee_l,
//                   Rajagopal's walker_knee) it takes the whole ω for both axes, so its Ḣu is not the
//                   derivative of its own velocity (0.11 rad/s² off on walker_knee at |u| ≤ 2 rad/s).
#pragma once

#include "myoknee/model/function.h"

#include <Simbody.h>

#include <array>
#include <memory>

namespace myoknee::model {

/// The six axis functions of one CustomJoint (rotations 0–2, translations 3–5).
struct CustomJointAxes {
  std::array<std::shared_ptr<const Function1D>, 6> function;
  std::array<int, 6> coordinate{{-1, -1, -1, -1, -1, -1}};  ///< index into the joint's q, −1 for a constant
  std::array<SimTK::UnitVec3, 6> axis;  ///< rotation axes a₁..a₃, translation axes b₁..b₃ (made independent)
};

/// Which bias acceleration Ḣu the mobilizer computes (see the top of this file).
enum class CustomJointBias {
  FunctionBased,  ///< Simbody's FunctionBased, as OpenSim computes it: the default, for parity with OpenSim
  Exact,          ///< the time derivative of the joint velocity (a correction of FunctionBased)
};

/// Adds the mobilizer for a CustomJoint with `nq` coordinates between `parent` (frame X_PF) and
/// `body` (frame X_BM).
SimTK::MobilizedBody addCustomJointMobilizer(SimTK::SimbodyMatterSubsystem& matter, SimTK::MobilizedBody& parent,
                                             const SimTK::Transform& X_PF, const SimTK::Body& body,
                                             const SimTK::Transform& X_BM, int nq, const CustomJointAxes& axes,
                                             CustomJointBias bias = CustomJointBias::FunctionBased);

}  // namespace myoknee::model
