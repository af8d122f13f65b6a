#include "myoknee/model/contact_mesh.h"

#include "myoknee/error.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace myoknee::model {
namespace {

/// Triangles that share a vertex with each triangle (itself excluded), as CSR arrays.
void buildNeighbours(ContactMesh& m) {
  const int nt = m.numTriangles();
  std::vector<std::vector<int>> byVertex(m.vertices.size());
  for (int t = 0; t < nt; ++t)
    for (int v : m.triangles[t]) byVertex[v].push_back(t);
  m.neighborStart.assign(nt + 1, 0);
  m.neighbors.clear();
  std::vector<int> scratch;
  for (int t = 0; t < nt; ++t) {
    scratch.clear();
    for (int v : m.triangles[t])
      for (int o : byVertex[v])
        if (o != t) scratch.push_back(o);
    std::sort(scratch.begin(), scratch.end());
    scratch.erase(std::unique(scratch.begin(), scratch.end()), scratch.end());
    m.neighbors.insert(m.neighbors.end(), scratch.begin(), scratch.end());
    m.neighborStart[t + 1] = static_cast<int>(m.neighbors.size());
  }
}

}  // namespace

ContactMesh buildContactMesh(const std::string& name, const model::TriangleMesh& mesh,
                             const ContactMeshProperties& properties, const model::TriangleMesh* back) {
  ContactMesh m;
  m.name = name;
  m.file = mesh.source;
  m.vertices = mesh.vertices;
  m.triangles = mesh.triangles;
  m.elasticModulus = properties.elasticModulus;
  m.poissonsRatio = properties.poissonsRatio;
  const int nt = m.numTriangles();
  if (nt == 0) throw InputError(inputMessage(mesh.source, "contact mesh '" + name + "'", "the mesh has no triangles"));
  m.normals.resize(nt);
  m.centers.resize(nt);
  m.areas.resize(nt);
  m.regions.resize(nt);
  for (int t = 0; t < nt; ++t) {
    const auto& tri = m.triangles[t];
    const Eigen::Vector3d& a = m.vertices[tri[0]];
    const Eigen::Vector3d& b = m.vertices[tri[1]];
    const Eigen::Vector3d& c = m.vertices[tri[2]];
    const Eigen::Vector3d cr = (b - a).cross(c - a);
    const double twiceArea = cr.norm();
    if (!(twiceArea > 0))
      throw InputError(inputMessage(mesh.source, "contact mesh '" + name + "'",
                                    fmt::format("triangle {} has zero area (no normal)", t)));
    m.normals[t] = cr / twiceArea;
    m.areas[t] = 0.5 * twiceArea;
    m.centers[t] = (a + b + c) / 3.0;
    std::uint8_t bits = 0;
    for (int k = 0; k < 3; ++k) bits |= static_cast<std::uint8_t>(1u << (2 * k + (m.centers[t][k] >= 0 ? 1 : 0)));
    m.regions[t] = bits;
  }
  buildNeighbours(m);
  m.bvh = std::make_shared<MeshBvh>(m.vertices, m.triangles);

  // Thickness: uniform, or cast along −n into the back mesh and clamped.
  m.thickness.assign(nt, properties.thickness);
  if (properties.useVariableThickness) {
    if (!back)
      throw InputError(inputMessage(mesh.source, "contact mesh '" + name + "'",
                                    "use_variable_thickness needs a mesh_back_file"));
    const MeshBvh backBvh(back->vertices, back->triangles);
    for (int t = 0; t < nt; ++t) {
      const Eigen::Vector3d dir = -m.normals[t];
      RayHit hit;
      double h = properties.minThickness;
      if (backBvh.intersect(m.centers[t], dir, 0.0, std::numeric_limits<double>::infinity(), hit)) {
        const auto& bt = back->triangles[hit.triangle];
        RayHit fine;
        if (intersectTriangle(m.centers[t], dir, back->vertices[bt[0]], back->vertices[bt[1]], back->vertices[bt[2]],
                              1e-6, fine))
          hit.distance = fine.distance;
        h = std::clamp(hit.distance, properties.minThickness, properties.maxThickness);
      }
      m.thickness[t] = h;
    }
  }
  return m;
}

}  // namespace myoknee::model
