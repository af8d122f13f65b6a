// Medial and lateral tibiofemoral contact forces from the knee joint reaction, by moment balance
// in the frontal plane about two contact points (Winby, Lloyd, Besier & Kirk 2009, J Biomech
// 42:2294–2300).
//
// The reaction on the tibia at the knee centre Mo, in the tibia frame (x anterior, y superior,
// z to the subject's right, OpenSim's convention for both legs): force f [N], moment m [N·m].
// Two contact forces push the tibia distally (−y) at points on the mediolateral axis through Mo,
// z_m and z_l [m] (right knee: z_l = +d_l, z_m = −d_m; left knee: z_l = −d_l, z_m = +d_m). They
// carry the compressive force and the frontal-plane (x) moment of the reaction:
//
//     F_m + F_l = C = −f_y                  (compressive positive)
//     z_m F_m + z_l F_l = m_x               ((0,0,z) × (0,−F,0) = (zF, 0, 0))
//     ⇒ F_m = (m_x − z_l C) / (z_m − z_l),  F_l = C − F_m.
//
// The shear components and the other two moments are not carried by the two points (they act
// through the condyles' geometry and the ligaments). Total = |f|, the magnitude that eTibia reports.
#pragma once

#include "myoknee/mechanics/joint_reaction.h"
#include "myoknee/mechanics/trial.h"
#include "myoknee/model/knee_side.h"
#include "myoknee/table.h"

#include <Eigen/Core>

#include <Simbody.h>

namespace myoknee::mechanics {

using model::KneeSide;  // model/knee_side.h

struct KneeCompartmentGeometry {
  /// Distances of the medial and lateral contact points from the knee centre along the tibia's
  /// mediolateral axis [m]. Default 20 mm each (a 40 mm intercondylar distance).
  double medialDistance = 0.020;
  double lateralDistance = 0.020;
  KneeSide side = KneeSide::Right;
};

struct KneeContactForces {
  double total = 0;        ///< |f| [N]
  double compressive = 0;  ///< −f_y [N], compressive positive
  double medial = 0;       ///< [N]
  double lateral = 0;      ///< [N]
};

/// The split above, from the reaction on the tibia at the knee centre in the tibia frame.
KneeContactForces calcKneeCompartmentForces(const SimTK::Vec3& force_T, const SimTK::Vec3& moment_T,
                                            const KneeCompartmentGeometry& geometry);

/// The knee contact table of every joint in `reactions` (loads on the child, in the child frame):
/// per joint <joint>_F_{total,compressive,medial,lateral} in N, then the same with _BW (divided by
/// `bodyWeight` [N]); the side of each knee from its child body's name (_l or _r; `base` gives the
/// distances). Throws InputError for a child body whose side cannot be told.
Table kneeContactTable(const Model& model, const JointReactionTrialResult& reactions, const KneeCompartmentGeometry& base,
                       double bodyWeight);

/// The knee's geometry for `joint`: `base` with the side from the child body's name (_l or _r).
/// Throws InputError for a child body whose side cannot be told.
KneeCompartmentGeometry kneeGeometryOf(const Model& model, const ReactionJoint& joint, const KneeCompartmentGeometry& base);

/// The medial and lateral force of one knee at every frame of a prepared trial as a linear map of
/// the muscle path tensions T (model order): F(f) = offset(f) + gain.row(f)·T. Exact, not a
/// linearisation: at fixed q, q̇, q̈ the reaction is affine in the applied path tensions
/// (joint_reaction.h: gravity, external loads, springs and ligaments are the offset), and the split
/// is linear in the reaction's −f_y and m_x. Built from one reaction pass per frame without muscle
/// force and one per muscle with a unit tension. The total |f| is not linear and not mapped.
struct KneeCompartmentMap {
  Eigen::VectorXd medialOffset, lateralOffset;  ///< frames [N]
  Eigen::MatrixXd medialGain, lateralGain;      ///< frames × model muscles [N/N]
};

/// The map of `kneeJoint` over the trial's frames (its q, q̇, q̈ and external loads). Throws
/// InputError for an unknown joint.
KneeCompartmentMap calcKneeCompartmentMap(const Model& model, const Trial& trial, const std::string& kneeJoint,
                                          const KneeCompartmentGeometry& base, const InverseDynamicsOptions& options = {});

}  // namespace myoknee::mechanics
