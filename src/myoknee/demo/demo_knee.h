// The demo leg with a 12-degree-of-freedom knee, made in code (no files): the knee on which
// `myoknee demo` runs COMAK.
#pragma once

#include "myoknee/io/table.h"
#include "myoknee/model/model.h"
#include "myoknee/model/spec.h"
#include "myoknee/solve/comak.h"

#include <string>
#include <vector>

namespace myoknee::demo {

/// The demo leg (makeDemoLegSpec + addDemoMuscles) with its knee made a 12-DoF knee:
/// - knee_r: a 6-DoF CustomJoint about the centre of the femoral condyles, flexion knee_angle_r
///   (primary, as in the 1-DoF leg) and the secondary knee_add_r, knee_rot_r, knee_tx_r,
///   knee_ty_r, knee_tz_r;
/// - a patella (patella_r) on a 6-DoF pf_r to the femur (pf_flex_r, pf_rot_r, pf_tilt_r, pf_tx_r,
///   pf_ty_r, pf_tz_r), all secondary;
/// - contact meshes made in code: two spherical condyles (radius 25 mm, 48 mm apart) in two
///   conforming tibial dishes (radius 29 mm); a trochlear groove about the flexion axis (radius
///   30 mm, V-shaped across with 20° facets, rounded) and a patella concave along it (34 mm) with
///   the same V; linear elastic foundation, cartilage 4 mm, E 10 MPa, ν 0.45; cells ≈ 1 mm;
/// - Blankevoort ligaments: MCL, LCL, ACL, PCL (femoral attachments on the flexion axis: nearly
///   isometric), MPFL, LPFL and the patellar tendon;
/// - the quadriceps (recfem, vaslat, vasmed) inserted on the patella; reserves (1 N or N·m) on the
///   secondary coordinates, as lenhart2015's reserve file has them.
/// Medial is −z (region 4 of the tibial mesh), lateral +z, as in a right knee's meshes.
model::ModelSpec makeDemoKneeLegSpec();

/// The secondary coordinates of the 12-DoF knee (knee_r but flexion, and pf_r), model order.
std::vector<std::string> demoKneeSecondary();

/// The settings `myoknee demo` runs COMAK with on `model` (makeDemoKneeLegSpec compiled). Primary:
/// the sagittal coordinates static optimisation solves, hip_flexion_r, knee_angle_r, ankle_angle_r
/// (no muscle of the demo leg spans hip adduction or rotation: they are prescribed). Secondary:
/// demoKneeSecondary(), with the seed authors' trust region (0.05 rad, 5 mm). The cost Σa², as static
/// optimisation's (no volume weights). Everything else: COMAK's defaults (force a·Fmax, as OpenSim
/// JAM; activations from 0.01; a retry with another proximal weight for a frame that has not converged).
solve::ComakSettings demoKneeComakSettings(const model::Model& model);

/// `coordinates` (of the 1-DoF leg: knee_angle_r and the rest) with a column of zeros for each
/// secondary coordinate of `model` that it lacks, for COMAK's trial (the secondary values are solved).
io::Table withSecondaryColumns(const model::Model& model, const io::Table& coordinates);

}  // namespace myoknee::demo
