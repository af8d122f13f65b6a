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

#include "myoknee/io/table.h"
#include "myoknee/mechanics/joint_reaction.h"

#include <Simbody.h>

namespace myoknee::mechanics {

enum class KneeSide { Left, Right };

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
io::Table kneeContactTable(const Model& model, const JointReactionTrialResult& reactions, const KneeCompartmentGeometry& base,
                           double bodyWeight);

}  // namespace myoknee::mechanics
