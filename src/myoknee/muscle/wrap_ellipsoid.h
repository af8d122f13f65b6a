// OpenSim's WrapEllipsoid (Loan's SIMM algorithm, OpenSim 4.x WrapEllipsoid::wrapLine), in the
// ellipsoid frame W (centre at the origin, semi-axes a along x_W, y_W, z_W):
//
//  1. No wrap when P or Q is inside (InsideRadius), when P and Q are collinear with the centre, or
//     unless the straight segment P→Q crosses the ellipsoid (both intersections strictly between P
//     and Q). A quadrant does not force a wrap; it only chooses the side (step 3).
//  2. The wrap plane contains P, Q and a surface point c1, chosen by the PathWrap's method:
//     - midpoint: c1 = the surface point nearest the midpoint of the chord r1r2 (the intersections);
//     - axial ("Frans"): along the chord, the point sv where the coordinate of the axis most parallel
//       to PQ is zero; c1 = nearest point of the central ellipse of the other two axes (sv kept on
//       that plane);
//     - hybrid (OpenSim's default): axial when PQ is within acos(0.9) of an axis, the "fan"
//       (normalised mean of sv→nearest-surface-point directions at 298 chord points, added to the
//       chord midpoint at OpenSim's length, the mean radius (a₀+a₁+a₂)/3, and projected on the surface) when it is farther than acos(0.7073), a blend
//       of the two in between; the axial weight fades out when its sv nears the chord ends (30 %).
//  3. With a quadrant (±x, ±y, ±z), a c1 on the forbidden side is mirrored onto the allowed side
//     and pulled toward the dividing plane by the fan weight, then projected on the surface.
//  4. Tangent points r1 (from P) and r2 (from Q) lie in the plane on c1's side of the line PQ; the
//     surface curve is the plane section between them on the side facing away from a0 (the point
//     where the plane meets the axis through the centre most normal to it), as OpenSim's
//     CalcDistanceOnEllipsoid sweeps the shorter angle about a0; with a quadrant, a curve that
//     leaves r1 back toward P (or reaches r2 from Q's side) is replaced by the far-side curve.
//
// Differences from OpenSim, on purpose: tangent points are exact (OpenSim iterates a damped Newton
// to 1e-8 from c1), the curve length is integrated exactly (OpenSim sums a polyline of 1-mm
// chords, ≤ 499 of them, which under-estimates by about (Δφ)²/24 per chord and steps when the chord
// count changes), and nearest points are solved to machine precision (OpenSim stops at a residual
// of 1e-9 of its sextic). No state is carried from the previous call (OpenSim seeds the axial
// method's tangent search with it when sv falls outside the chord).
#pragma once

#include "myoknee/muscle/wrap_geometry.h"

#include <string>

namespace myoknee::muscle {

using model::EllipsoidMethod;
using model::parseEllipsoidMethod;

/// The wrap of segment P→Q (in W) over the ellipsoid with semi-axes `radii`, as OpenSim computes it.
WrapResult wrapEllipsoidOpenSim(const SimTK::Vec3& p, const SimTK::Vec3& q, const SimTK::Vec3& radii, Quadrant quadrant,
                                EllipsoidMethod method);

/// The point of the ellipsoid nearest x (Eberly's construction: x_i = a_i² u_i / (t + a_i²) with
/// the largest root t of Σ (a_i u_i / (t + a_i²))² = 1). With `keepAxis` ≥ 0, or when a coordinate of
/// x is zero (OpenSim's special case), that coordinate is kept and the nearest point of the central
/// ellipse of the other two axes is returned. `root`, when given, is Newton's start for t (NaN: none;
/// a nearby point's root saves steps) and receives this point's t.
SimTK::Vec3 nearestPointOnEllipsoid(const SimTK::Vec3& radii, const SimTK::Vec3& x, int keepAxis = -1,
                                    double* root = nullptr);

}  // namespace myoknee::muscle
