// Geometry paths of muscles and ligaments: ordered points fixed on bodies, with
// ConditionalPathPoints active in a coordinate range. Length, lengthening speed and the body
// forces of a path tension.
//
// Stage status: straight segments between the active points. Wrapping over wrap objects and
// MovingPathPoints come with the muscles stage; a path that has them is compiled with
// `wrapsIgnored` / `hasMovingPoints` set so that callers can report it.
#pragma once

#include "myoknee/model/ids.h"

#include <SimTKcommon/SmallMatrix.h>
#include <SimTKcommon/Mechanics.h>

#include <vector>

namespace myoknee::model {
class Model;
class Data;
}

namespace myoknee::muscle {

struct PathPoint {
  model::BodyId body;
  SimTK::Vec3 p_B{0};                ///< location in the body frame
  model::CoordinateId coordinate;    ///< ConditionalPathPoint: active while coordinate ∈ [rangeMin, rangeMax]
  double rangeMin = 0, rangeMax = 0;
  bool conditional() const { return coordinate.valid(); }
};

struct GeometryPath {
  std::vector<PathPoint> points;
  int wrapsIgnored = 0;      ///< PathWraps in the file that this stage does not apply
  bool hasMovingPoints = false;
};

/// Workspace for one path evaluation (sized once; no allocation per frame).
struct PathState {
  std::vector<SimTK::Vec3> p_G, v_G;  ///< active points in ground, their velocities
  std::vector<int> active;            ///< indices of the active points
  double length = 0, lengtheningSpeed = 0;
};

/// Positions (and, if `withSpeed`, velocities) of the active points, the length and the
/// lengthening speed. The state must be realized to Position (Velocity for speed).
void calcPathState(const model::Model& model, const model::Data& data, const GeometryPath& path, bool withSpeed,
                   PathState& out);

/// Adds the body forces of a tension T (N, pulling the points together along each segment) to
/// `bodyForces`, from a PathState computed at the same state.
void addInPathTension(const model::Model& model, const model::Data& data, const GeometryPath& path,
                      const PathState& ps, double tension, SimTK::Vector_<SimTK::SpatialVec>& bodyForces);

}  // namespace myoknee::muscle
