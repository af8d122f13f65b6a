// Kinematics stages: coordinates into the state, body poses, marker positions and Jacobians.
#pragma once

#include "myoknee/model/data.h"
#include "myoknee/model/realize.h"
#include "myoknee/table.h"

namespace myoknee::mechanics {

using model::Data;
using model::Model;

/// Coordinates of a trial in SI units from an OpenSim .mot/.sto: columns matched by coordinate
/// name (also OpenSim 4 state paths "/jointset/<joint>/<coord>/value"); rotational coordinates
/// converted from degrees when the file says inDegrees=yes, by the file's degrees rule
/// (io/degrees_rule.h: OpenSim 4 converts Rotational coordinates only, not Coupled ones; an
/// OpenSim 3.x file converted those declared rotational). A model coordinate missing from the file is an
/// InputError unless it is locked (then its default value is used) or the dependent coordinate of a
/// coupler (then scale·f(independent), as the coupler makes it: a 1-DoF knee's coupled coordinate,
/// e.g. `couple-knee`'s knee_flex_r_beta, from coordinates of the 12-DoF model). Rows: table rows; columns:
/// model coordinate order. Plausibility errors (column, time): Rotational beyond ±720°, Translational beyond ±100 m.
Eigen::MatrixXd coordinatesFromTable(const Model& model, const Table& table);

using model::applyCouplers;
using model::calcPositionKinematics;
using model::calcVelocityKinematics;

/// Marker positions in ground at the realized state. Writes data.markers_G.
void calcMarkerPositions(const Model& model, Data& data);

/// ∂(marker position in ground)/∂q at the realized state, rows 3·marker, columns in coordinate
/// order. Writes data.markerJacobian.
void calcMarkerJacobian(const Model& model, Data& data);

/// Pose of a body in ground (X_GB) at the realized state.
SimTK::Transform getBodyTransform(const Model& model, const Data& data, model::BodyId body);

}  // namespace myoknee::mechanics
