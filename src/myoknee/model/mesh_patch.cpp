// Contact patches from meshes (mesh_patch.h).
#include "myoknee/model/mesh_patch.h"

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <algorithm>
#include <cstdint>
#include <map>
#include <numeric>
#include <utility>
#include <vector>

namespace myoknee::model {

TriangleMesh mapMesh(const TriangleMesh& mesh, const Eigen::Matrix3d& A, const Eigen::Vector3d& t) {
  TriangleMesh out;
  out.source = mesh.source;
  out.vertices.reserve(mesh.vertices.size());
  for (const auto& v : mesh.vertices) out.vertices.push_back(A * v + t);
  out.triangles = mesh.triangles;
  if (A.determinant() < 0)
    for (auto& tri : out.triangles) std::swap(tri[1], tri[2]);
  return out;
}

namespace {

// Union-find over vertices: the connected pieces of a set of faces.
int findRoot(std::vector<int>& parent, int i) {
  while (parent[static_cast<size_t>(i)] != i) {
    parent[static_cast<size_t>(i)] = parent[static_cast<size_t>(parent[static_cast<size_t>(i)])];
    i = parent[static_cast<size_t>(i)];
  }
  return i;
}

// The faces of `mesh` listed in `faces`, vertices renumbered.
TriangleMesh subMesh(const TriangleMesh& mesh, const std::vector<int>& faces) {
  TriangleMesh out;
  out.source = mesh.source;
  std::vector<int> index(mesh.vertices.size(), -1);
  for (int f : faces) {
    std::array<int, 3> tri{};
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.triangles[static_cast<size_t>(f)][static_cast<size_t>(k)];
      if (index[static_cast<size_t>(v)] < 0) {
        index[static_cast<size_t>(v)] = static_cast<int>(out.vertices.size());
        out.vertices.push_back(mesh.vertices[static_cast<size_t>(v)]);
      }
      tri[static_cast<size_t>(k)] = index[static_cast<size_t>(v)];
    }
    out.triangles.push_back(tri);
  }
  return out;
}

}  // namespace

PatchSelection selectFacesNear(const TriangleMesh& subject, const MeshClosestPoint& reference, double maxDistance,
                               double minNormalCosine) {
  PatchSelection out;
  std::vector<int> candidates;
  for (size_t f = 0; f < subject.triangles.size(); ++f) {
    const auto& t = subject.triangles[f];
    const Eigen::Vector3d& a = subject.vertices[static_cast<size_t>(t[0])];
    const Eigen::Vector3d& b = subject.vertices[static_cast<size_t>(t[1])];
    const Eigen::Vector3d& c = subject.vertices[static_cast<size_t>(t[2])];
    const Eigen::Vector3d n = (b - a).cross(c - a);
    if (!(n.norm() > 0)) continue;
    const ClosestPoint near = reference.find((a + b + c) / 3);
    if (near.triangle < 0 || near.distance > maxDistance) continue;
    if (n.normalized().dot(reference.normal(near.triangle)) < minNormalCosine) continue;
    candidates.push_back(static_cast<int>(f));
  }
  out.candidates = static_cast<int>(candidates.size());
  // The largest piece connected through shared vertices.
  std::vector<int> parent(subject.vertices.size());
  std::iota(parent.begin(), parent.end(), 0);
  for (int f : candidates) {
    const auto& t = subject.triangles[static_cast<size_t>(f)];
    const int r0 = findRoot(parent, t[0]);
    for (int k = 1; k < 3; ++k) {
      const int rk = findRoot(parent, t[static_cast<size_t>(k)]);
      if (rk != r0) parent[static_cast<size_t>(rk)] = r0;
    }
  }
  std::map<int, int> size;
  for (int f : candidates) ++size[findRoot(parent, subject.triangles[static_cast<size_t>(f)][0])];
  int best = -1, bestSize = 0;
  for (const auto& [root, n] : size)
    if (n > bestSize) best = root, bestSize = n;
  std::vector<int> kept;
  for (int f : candidates)
    if (findRoot(parent, subject.triangles[static_cast<size_t>(f)][0]) == best) kept.push_back(f);
  out.kept = static_cast<int>(kept.size());
  out.patch = subMesh(subject, kept);
  return out;
}

ProjectionReport projectOntoMesh(TriangleMesh& mesh, const MeshClosestPoint& surface) {
  ProjectionReport r;
  for (auto& v : mesh.vertices) {
    const ClosestPoint c = surface.find(v);
    if (c.triangle < 0) continue;
    r.meanDistance += c.distance;
    r.maxDistance = std::max(r.maxDistance, c.distance);
    v = c.point;
  }
  if (!mesh.vertices.empty()) r.meanDistance /= static_cast<double>(mesh.vertices.size());
  return r;
}

double meshArea(const TriangleMesh& mesh) {
  double a = 0;
  for (const auto& t : mesh.triangles)
    a += 0.5 * (mesh.vertices[static_cast<size_t>(t[1])] - mesh.vertices[static_cast<size_t>(t[0])])
                   .cross(mesh.vertices[static_cast<size_t>(t[2])] - mesh.vertices[static_cast<size_t>(t[0])])
                   .norm();
  return a;
}

int countBoundaryEdges(const TriangleMesh& mesh) {
  std::map<std::pair<int, int>, int> uses;
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      const int a = t[static_cast<size_t>(k)], b = t[static_cast<size_t>((k + 1) % 3)];
      ++uses[{std::min(a, b), std::max(a, b)}];
    }
  int n = 0;
  for (const auto& [edge, count] : uses) n += count == 1 ? 1 : 0;
  return n;
}

}  // namespace myoknee::model
