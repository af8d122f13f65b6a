// A contact mesh (Smith2018ContactMesh) in its own frame: per-triangle geometry, neighbours,
// elastic-layer properties (uniform or variable thickness) and the BVH used for ray casting.
#pragma once

#include "myoknee/model/triangle_mesh.h"
#include "myoknee/model/mesh_bvh.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace myoknee::model {

/// Elastic-layer properties of a contact mesh (SI units).
struct ContactMeshProperties {
  double elasticModulus = 1e6;  ///< E [Pa]
  double poissonsRatio = 0.45;  ///< ν, must be < 0.5
  double thickness = 0.005;     ///< uniform layer thickness [m]
  bool useVariableThickness = false;
  double minThickness = 0.001, maxThickness = 0.01;  ///< bounds of the variable thickness [m]
};

/// Region bits of a triangle by the signs of its centre's x, y, z in the mesh frame, in
/// OpenSim JAM's order [−x, +x, −y, +y, −z, +z]. Right-knee meshes: region 4 (−z) is medial,
/// region 5 (+z) lateral.
enum ContactRegion : int { kRegionMinusX = 0, kRegionPlusX, kRegionMinusY, kRegionPlusY, kRegionMedial, kRegionLateral };
constexpr int kNumContactRegions = 6;

/// An immutable contact mesh; every per-triangle array has numTriangles() entries.
struct ContactMesh {
  std::string name;
  std::string file;
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;
  std::vector<Eigen::Vector3d> normals;   ///< unit, (v1−v0)×(v2−v0): must face the opposing mesh
  std::vector<Eigen::Vector3d> centers;   ///< vertex mean
  std::vector<double> areas;              ///< [m²]
  std::vector<double> thickness;          ///< elastic layer thickness per triangle [m]
  std::vector<std::uint8_t> regions;      ///< bit r set when the triangle is in region r
  /// Triangles sharing a vertex with triangle i: neighbors[neighborStart[i] .. neighborStart[i+1]).
  std::vector<int> neighborStart, neighbors;
  double elasticModulus = 0, poissonsRatio = 0;
  std::shared_ptr<const MeshBvh> bvh;

  int numTriangles() const { return static_cast<int>(triangles.size()); }
};

/// Builds a contact mesh. With properties.useVariableThickness, each triangle's thickness is the
/// distance from its centre along −normal to `back` (the bone or implant back side), clamped to
/// [minThickness, maxThickness]; a ray that misses the back mesh gets minThickness (OpenSim JAM;
/// its d > max → min is a defect: here d > max → max). Throws InputError naming the mesh and the
/// file for a degenerate triangle (zero area), for no triangles, or for variable thickness
/// without a back mesh.
ContactMesh buildContactMesh(const std::string& name, const model::TriangleMesh& mesh,
                             const ContactMeshProperties& properties, const model::TriangleMesh* back = nullptr);

}  // namespace myoknee::model
