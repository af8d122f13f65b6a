// Geometry paths of muscles and ligaments with OpenSim's semantics (GeometryPath): fixed points,
// ConditionalPathPoints (active while a coordinate is in range), MovingPathPoints (location
// components as functions of coordinates) and PathWraps over wrap objects. Length, lengthening
// speed, the body and mobility forces of a path tension, and moment arms.
//
// Wrapping follows GeometryPath::applyWrapObjects: each PathWrap in order considers the segments
// between the first and last active points of its range (1-based, −1 = all) in the current path
// (tangent points of earlier wraps included), takes the first segment that wraps mandatorily, else
// the wrapped one that lengthens the path least, and inserts its two tangent points; with two or
// more wraps this is repeated (up to 8 times) until the length changes by less than 0.5 mm.
#pragma once

#include "myoknee/model/ids.h"
#include "myoknee/model/path.h"
#include "myoknee/muscle/wrap_ellipsoid.h"
#include "myoknee/muscle/wrap_geometry.h"

#include <SimTKcommon/SmallMatrix.h>
#include <SimTKcommon/Mechanics.h>
#include <SimTKcommon/Simmatrix.h>
#include <Eigen/Core>

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace myoknee::model {
class Model;
class Data;
class Function1D;
}

namespace myoknee::muscle {

using model::GeometryPath;
using model::PathNode;
using model::PathPoint;
using model::PathState;
using model::PathWrap;
using model::WrapObject;

/// Nodes, length and (if `withSpeed`) lengthening speed at the state, which must be realized to
/// Position (Velocity for speed); data.q (and data.qdot) must match it. The speed is
/// Σ_segments û·(v_b − v_a), with tangent points moving with their wrap body (exact for
/// geodesic wraps by the envelope theorem). Writes `out`.
void calcPathState(const model::Model& model, const model::Data& data, const GeometryPath& path, bool withSpeed,
                   PathState& out);

/// Adds the forces of a tension T (N) to `bodyForces` (segment forces at both ends of every
/// straight segment; tangent points act on their wrap body, which carries the net contact force)
/// and to `mobilityForces` (MovingPathPoints: F·∂p/∂q). By virtual work Σ τ δq = −T δL.
void addInPathTension(const model::Model& model, const model::Data& data, const GeometryPath& path,
                      const PathState& ps, double tension, SimTK::Vector_<SimTK::SpatialVec>& bodyForces,
                      SimTK::Vector& mobilityForces);

/// Moment arms r_q = −∂L/∂q for every coordinate (model order), from the generalized forces of a
/// unit tension (couplers not applied: each coordinate varied alone). Uses data's path workspace.
void calcMomentArms(const model::Model& model, model::Data& data, const GeometryPath& path, const PathState& ps,
                    Eigen::Ref<Eigen::VectorXd> momentArms);

/// Coordinates whose motion can change the path's length: those of the joints between the
/// path's bodies (including wrap bodies) and the coordinates of its moving points. Model order.
std::vector<model::CoordinateId> spannedCoordinates(const model::Model& model, const GeometryPath& path);

}  // namespace myoknee::muscle
