// Wrapping kernels: the shortest path of a line segment P→Q over one wrap surface, in the wrap
// object's own frame W (OpenSim's conventions: cylinder axis along z_W, sphere and ellipsoid
// centred at the origin with semi-axes along x_W, y_W, z_W). Pure functions of a few numbers.
//
// Semantics of OpenSim's WrapObject::wrapLine (WrapCylinder, WrapSphere, WrapEllipsoid; Loan,
// SIMM / OpenSim 4.x), as implemented here:
//  - an end point inside the object gives InsideRadius (no wrap of that segment);
//  - unconstrained ("all"): the segment wraps only when the straight segment P→Q passes through
//    the object (Mandatory); it wraps on the shorter side;
//  - a quadrant (+x, -x, +y, -y, +z, -z; "x" means "+x") allows only the side whose arc midpoint has
//    that sign on that axis. A segment that crosses the object wraps on the allowed side
//    (Mandatory); a segment that misses the object on the allowed side does not wrap; one that
//    passes on the forbidden side is forced around the allowed side (Wrapped);
//  - the path P → r1 (tangent point) → surface curve → r2 → Q is tangent at r1 and r2.
// Cylinder: exact geodesic of the infinite cylinder (a helix; OpenSim's "spiral" path), length
// √(S² + Δz²) with S the projected path length. Sphere: great circle in the plane of P, Q and the
// centre (exact geodesic). Ellipsoid: OpenSim's algorithm in wrap_ellipsoid.h; wrapEllipsoid here is the
// shortest plane section, kept as a lower bound of every planar path.
#pragma once

#include "myoknee/model/path.h"

#include <SimTKcommon/SmallMatrix.h>

#include <string>

namespace myoknee::muscle {

enum class WrapStatus { NoWrap, InsideRadius, Wrapped, Mandatory };

using model::parseQuadrant;
using model::Quadrant;

/// Result of one wrap, in the wrap frame: tangent points r1 (after P) and r2 (before Q) and the
/// length of the surface curve between them (m).
struct WrapResult {
  WrapStatus status = WrapStatus::NoWrap;
  SimTK::Vec3 r1{0}, r2{0};
  double arcLength = 0;
  bool wrapped() const { return status == WrapStatus::Wrapped || status == WrapStatus::Mandatory; }
  /// Total P→r1→arc→r2→Q length.
  double pathLength(const SimTK::Vec3& p, const SimTK::Vec3& q) const {
    return (r1 - p).norm() + arcLength + (q - r2).norm();
  }
};

/// Infinite cylinder of radius R about z_W (the helical geodesic).
WrapResult wrapCylinder(const SimTK::Vec3& p, const SimTK::Vec3& q, double radius, Quadrant quadrant);

/// Sphere of radius R at the origin (great-circle arc in the plane of P, Q and the centre).
WrapResult wrapSphere(const SimTK::Vec3& p, const SimTK::Vec3& q, double radius, Quadrant quadrant);

/// Ellipsoid with semi-axes `radii` at the origin. The surface curve is a plane section of the
/// ellipsoid by a plane containing P and Q: the plane is chosen, among those through P and Q,
/// as the one that makes the path shortest (1-D Brent minimisation over the plane's angle about
/// the line PQ, started at the plane through the centre), so the result is the shortest planar
/// path — the geodesic when it is planar (spheres, paths in a symmetry plane) and a close
/// approximation otherwise. Tangent points follow from the affine map of the ellipsoid onto the unit
/// sphere (tangency is affine-invariant); the section's arc length is integrated by 24-point
/// Gauss–Legendre quadrature in real space. OpenSim's hybrid/midpoint/axial methods pick the plane
/// differently (through a point of the surface nearest the segment's midpoint or along an axis)
/// and sample the curve in 1-mm chords: see wrapEllipsoidOpenSim (wrap_ellipsoid.h), which the paths use.
WrapResult wrapEllipsoid(const SimTK::Vec3& p, const SimTK::Vec3& q, const SimTK::Vec3& radii, Quadrant quadrant);

/// Torus about z_W: centre circle of radius `outerRadius` in the z = 0 plane, tube radius
/// `innerRadius`. OpenSim's WrapTorus (after SIMM's torus_wrap): the path is threaded through the
/// ring. The point c of the centre circle nearest the line PQ is found (local minima of the distance
/// from the line to the circle searched from both ends; the nearer one, or with a quadrant the one on
/// the allowed side, else no wrap); a cylinder of radius `innerRadius` is placed at c with its x axis
/// toward the torus centre, y = −z_W and z tangent to the circle, and the segment is wrapped over
/// it with quadrant +x (so the path stays inside the hole). Not a geodesic of the torus: moment arms
/// by virtual work and −dL/dq differ where c moves with P and Q.
WrapResult wrapTorus(const SimTK::Vec3& p, const SimTK::Vec3& q, double innerRadius, double outerRadius, Quadrant quadrant);

}  // namespace myoknee::muscle
