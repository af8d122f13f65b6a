// Joint mechanics at given kinematics, as OpenSim JAM's JointMechanicsTool and ForceReporter report
// them: per frame, every contact pair's total and regional resultants (force, moment, centres of
// pressure and proximity, area, mean and max pressure and proximity, in the casting mesh frame)
// and every ligament's forces, length, speed and strain, with JAM's column labels; and the poses of
// chosen frames relative to others (translations and body-fixed x-y-z angles).
#pragma once

#include "myoknee/model/data.h"
#include "myoknee/model/frame_table.h"
#include "myoknee/table.h"

#include <Eigen/Core>

#include <functional>
#include <vector>

namespace myoknee::mechanics {

/// The pose of `child` in `parent` (e.g. /bodyset/tibia_r/tibia_implant in /bodyset/femur_r/femur_implant).
struct FramePoseRequest {
  model::Frame child, parent;
};

struct JointMechanicsSettings {
  bool ligamentDamping = true;  ///< lengthening speeds (from q̇) drive the ligament damping; false: quasi-static
  std::vector<FramePoseRequest> framePoses;
};

/// Resolves CHILD:PARENT frame names in `frames` (`context` names the asker in errors).
FramePoseRequest parseFramePose(const model::FrameTable& frames, const std::string& childColonParent, const std::string& context);

/// The contact table's header line on its undefined values: a centre of pressure (proximity) of
/// a region where no triangle has pressure (proximity) > 0 has no value; the table writes 0, and
/// that region's max_pressure (max_proximity) of 0 flags it.
inline constexpr const char* kUndefinedCentres =
    "center_of_pressure and center_of_proximity are 0 where undefined: where max_pressure (max_proximity) of the same region is 0 "
    "(no contact: contact_area 0, contact force 0); no NaN is written";

struct JointMechanicsTables {
  /// `<force>.<casting mesh>.num_contacting_triangles`, `.total.<metric>`, `.regional.<metric>_<0..5>`
  /// and, for a casting mesh on a tibia, `.medial.<metric>` and `.lateral.<metric>` (the insert's
  /// compartments, model/insert_compartments.h) (metrics contact_area, mean/max_proximity,
  /// center_of_proximity_x|y|z, mean/max_pressure, center_of_pressure_x|y|z, contact_force_x|y|z,
  /// contact_moment_x|y|z). Centres that are undefined (no pressure or proximity in the region or
  /// compartment) are 0 (kUndefinedCentres, in its comments).
  Table contact;
  /// `<ligament>.force_total`, `.force_spring`, `.force_damping`, `.length`, `.lengthening_speed`, `.strain`.
  Table ligaments;
  /// Per request `<child>_in_<parent>.tx|ty|tz` [m] (C's origin in P, expressed in P) and `.rx|ry|rz`
  /// [degrees] (body-fixed x-y-z angles of R_PC), names the frames' last path elements; inDegrees.
  Table framePoses;
  double maxContactForce = 0;  ///< largest |total force| of any pair [N]
};

/// Called after each frame's evaluation (data holds its contacts), e.g. to write pressure maps.
using JointMechanicsFrameHook = std::function<void(int frame, const model::Data& data)>;

/// Evaluates frames × coordinates q (and q̇, same shape) at `time`. Writes nothing to disk.
JointMechanicsTables calcJointMechanics(const model::Model& model, const std::vector<double>& time, const Eigen::MatrixXd& q,
                                        const Eigen::MatrixXd& qdot, const JointMechanicsSettings& settings = {},
                                        const JointMechanicsFrameHook& hook = {});

/// The tibiofemoral contact force (total, medial, lateral [N], one row per frame) from `contact`
/// (JointMechanicsTables::contact). `pairs`: one contact force (total |F|; medial and lateral the
/// casting insert's compartments, model/insert_compartments.h, when the table has them, else the
/// casting mesh's regions 4 and 5 of a right knee, 5 and 4 of a left one, told by `kneeJoint`'s
/// _l) or two (medial, lateral; total = |F_medial| + |F_lateral|, as they are reported in their own
/// mesh frames). Throws InputError for a pair without columns in `contact`.
Table tibiofemoralContact(const Table& contact, const std::vector<std::string>& pairs, const std::string& kneeJoint);

}  // namespace myoknee::mechanics
