// The geometry-path elements the Model holds for muscles and ligaments (OpenSim's GeometryPath:
// fixed, conditional and moving points, PathWraps over wrap objects) and the per-thread path
// state; the path algorithms are in muscle/path.h, the wrapping kernels in muscle/wrap_*.h.
#pragma once

#include "myoknee/model/function.h"
#include "myoknee/model/ids.h"

#include <SimTKcommon/SmallMatrix.h>
#include <SimTKcommon/Mechanics.h>

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace myoknee::model {

/// Quadrant constraint of a wrap object: axis 0/1/2 (x/y/z) and sign ±1, or sign 0 for "all".
struct Quadrant {
  int axis = 0;
  int sign = 0;
};

/// Parses OpenSim's quadrant strings ("all", "x", "+x", "-x", ..., case-insensitive); returns
/// false for anything else.
bool parseQuadrant(const std::string& text, Quadrant& out);

/// How OpenSim's WrapEllipsoid chooses its wrap plane (muscle/wrap_ellipsoid.h).
enum class EllipsoidMethod { Hybrid, Midpoint, Axial };

/// Parses a PathWrap <method> ("hybrid", "midpoint", "axial"; case-insensitive; empty = hybrid).
bool parseEllipsoidMethod(const std::string& text, EllipsoidMethod& out);

/// A wrap object fixed on a body: pose X_BW of its frame in the body, kind and dimensions.
struct WrapObject {
  enum class Kind { Ellipsoid, Cylinder, Sphere, Torus };
  std::string name;
  Kind kind = Kind::Ellipsoid;
  BodyId body;
  SimTK::Transform X_BW;
  SimTK::Vec3 radii{0};   ///< ellipsoid semi-axes; sphere and cylinder: radius in [0]; torus: inner, outer radius
  double length = 0;      ///< cylinder length (recorded; the wrap treats the cylinder as infinite)
  Quadrant quadrant;
  bool active = true;
};

struct PathPoint {
  BodyId body;
  SimTK::Vec3 p_B{0};                ///< location in the body frame (fixed part of a moving point)
  CoordinateId coordinate;    ///< ConditionalPathPoint: active while coordinate ∈ [rangeMin, rangeMax]
  double rangeMin = 0, rangeMax = 0;
  /// MovingPathPoint: p_B = X_BF · (f_x(q_x), f_y(q_y), f_z(q_z)); a component without function keeps
  /// p_F's value.
  SimTK::Transform X_BF;
  SimTK::Vec3 p_F{0};
  std::array<std::shared_ptr<const Function1D>, 3> location;
  std::array<CoordinateId, 3> locationCoordinate;
  bool conditional() const { return coordinate.valid(); }
  bool moving() const { return location[0] || location[1] || location[2]; }
};

/// A PathWrap: wrap object index into Model::wrapObjects() and the 0-based inclusive range of
/// path points it may wrap.
struct PathWrap {
  int object = -1;
  std::string method = "hybrid";
  EllipsoidMethod ellipsoidMethod = EllipsoidMethod::Hybrid;  ///< method parsed (used by ellipsoids)
  int rangeBegin = 0, rangeEnd = 0;
};

struct GeometryPath {
  std::vector<PathPoint> points;
  std::vector<PathWrap> wraps;
  /// Repetitions of the wrap pass for paths with two or more wraps, and the length change (m)
  /// that stops them: OpenSim's 8 and 0.5 mm. The stopped path is not fully converged, so
  /// −dL/dq and the virtual-work moment arm differ by up to ~1e-5 m on such paths (GC5 gasmed);
  /// e.g. 50 and 1e-13 converge them.
  int wrapIterations = 8;
  double wrapTolerance = 0.0005;
};

/// A point of the computed path: an active path point or a wrap tangent point.
struct PathNode {
  BodyId body;
  SimTK::Vec3 p_B{0}, p_G{0}, v_G{0};
  int point = -1;         ///< index into GeometryPath::points, −1 for a tangent point
  int wrap = -1;          ///< index into GeometryPath::wraps for tangent points
  double arcToNext = 0;   ///< first tangent point of a wrap: surface length to the second
};

/// Workspace and result of one path evaluation (sized once; no allocation per frame).
struct PathState {
  std::vector<PathNode> nodes;
  std::vector<char> wrapped;  ///< per PathWrap: wrapped at this state
  double length = 0, lengtheningSpeed = 0;
  void reserve(const GeometryPath& path);
};

}  // namespace myoknee::model
