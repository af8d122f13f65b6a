// Making contact patches from meshes: mapping a mesh by a linear transform (re-winding its
// triangles when the map mirrors, so that normals keep facing outward), selecting the faces of a
// subject's closed implant that lie on a registered template patch, projecting a patch onto a
// surface, and the facts a patch is checked by (area, boundary edges). Used by the knee graft
// (mechanics/knee_graft.h).
#pragma once

#include "myoknee/model/mesh_closest_point.h"
#include "myoknee/model/triangle_mesh.h"

#include <Eigen/Core>

namespace myoknee::model {

/// v ↦ A·v + t for every vertex. When det A < 0 (a mirror) the two last vertices of every
/// triangle are swapped, so that (v1 − v0) × (v2 − v0) still points out of the surface: ray
/// casting (Smith2018 contact) relies on that orientation.
TriangleMesh mapMesh(const TriangleMesh& mesh, const Eigen::Matrix3d& A, const Eigen::Vector3d& t);

/// What selectFacesNear kept.
struct PatchSelection {
  TriangleMesh patch;      ///< the kept faces, vertices renumbered (unused ones dropped)
  int candidates = 0;      ///< faces passing the distance and normal tests
  int kept = 0;            ///< faces of the largest connected piece among them
};

/// The faces of `subject` whose centroid lies within `maxDistance` of `reference` and whose
/// normal has a cosine ≥ `minNormalCosine` with the normal of the reference triangle nearest to
/// it; of those, the largest piece connected through shared vertices. Both meshes in one frame.
PatchSelection selectFacesNear(const TriangleMesh& subject, const MeshClosestPoint& reference, double maxDistance,
                               double minNormalCosine);

/// How far projectOntoMesh moved the vertices.
struct ProjectionReport {
  double meanDistance = 0, maxDistance = 0;
};

/// Moves every vertex of `mesh` to its closest point on `surface` (triangulation kept).
ProjectionReport projectOntoMesh(TriangleMesh& mesh, const MeshClosestPoint& surface);

/// Σ triangle areas [units²].
double meshArea(const TriangleMesh& mesh);

/// Edges used by exactly one triangle (0 for a closed surface).
int countBoundaryEdges(const TriangleMesh& mesh);

}  // namespace myoknee::model
