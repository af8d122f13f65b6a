// Synthetic contact meshes for the contact tests: a flat grid and a spherical cap, both
// mirror-symmetric about z = 0, with normals chosen by the caller; a two-dish insert and its pair
// of spherical condyles, mirror-symmetric about the insert's middle.
#pragma once

#include "myoknee/io/mesh.h"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <initializer_list>

namespace myoknee::test {

/// Appends the triangle (a, b, c) wound so that its normal points along `toward`.
inline void addTriangle(model::TriangleMesh& m, int a, int b, int c, const Eigen::Vector3d& toward) {
  const Eigen::Vector3d n = (m.vertices[b] - m.vertices[a]).cross(m.vertices[c] - m.vertices[a]);
  if (n.dot(toward) >= 0) m.triangles.push_back({a, b, c});
  else m.triangles.push_back({a, c, b});
}

/// A height field y = f(x, z) on [−half, half]² with `cells` cells a side (even, so z = 0 is a
/// grid line), each cell cut along a diagonal mirrored across z = 0. Normals toward ±y.
template <class F>
model::TriangleMesh heightField(double half, int cells, F f, double normalY) {
  model::TriangleMesh m;
  const double s = 2 * half / cells;
  auto id = [&](int i, int k) { return i * (cells + 1) + k; };
  for (int i = 0; i <= cells; ++i)
    for (int k = 0; k <= cells; ++k) {
      const double x = -half + i * s, z = (k - cells / 2) * s;
      m.vertices.emplace_back(x, f(x, z), z);
    }
  const Eigen::Vector3d toward(0, normalY, 0);
  for (int i = 0; i < cells; ++i)
    for (int k = 0; k < cells; ++k) {
      const bool upper = k >= cells / 2;
      if (upper) {
        addTriangle(m, id(i, k), id(i + 1, k), id(i + 1, k + 1), toward);
        addTriangle(m, id(i, k), id(i + 1, k + 1), id(i, k + 1), toward);
      } else {
        addTriangle(m, id(i, k + 1), id(i + 1, k + 1), id(i + 1, k), toward);
        addTriangle(m, id(i, k + 1), id(i + 1, k), id(i, k), toward);
      }
    }
  m.source = "synthetic";
  return m;
}

/// The plane y = 0, normal +y.
inline model::TriangleMesh planeMesh(double half, int cells) {
  return heightField(half, cells, [](double, double) { return 0.0; }, +1.0);
}

/// The lower cap of a sphere of radius R centred at (0, R, 0) (lowest point at the origin),
/// normals outward (−y near the bottom). Vertices lie on the sphere.
inline model::TriangleMesh sphereCapMesh(double R, double half, int cells) {
  return heightField(half, cells, [R](double x, double z) { return R - std::sqrt(R * R - x * x - z * z); }, -1.0);
}

/// A tibial insert of two spherical dishes y = (x² + (z − z_i)²)/(2ρ) (ρ = `dishRadius`) around
/// z_i = middle ± `dish`, on [−0.04, 0.04] m in x and middle + [−0.04, 0.04] m in z, normals +y:
/// mirror-symmetric about z = middle, its dwell points at (0, 0, middle ± dish).
inline model::TriangleMesh twoDishInsert(double middle, double dish, double dishRadius) {
  model::TriangleMesh m = heightField(0.04, 160, [=](double x, double z) {
    const double d = std::min(std::abs(z - dish), std::abs(z + dish));
    return (x * x + d * d) / (2 * dishRadius);
  }, +1.0);
  for (auto& v : m.vertices) v.z() += middle;
  return m;
}

/// Spherical condyles of radius R (caps of half-width 12 mm, normals outward) with their lowest
/// points at (0, −depth, z) for each z in `centres`.
inline model::TriangleMesh condyles(double R, double depth, std::initializer_list<double> centres) {
  const model::TriangleMesh cap = sphereCapMesh(R, 0.012, 48);
  model::TriangleMesh m;
  for (double z : centres) {
    const int base = static_cast<int>(m.vertices.size());
    for (const auto& v : cap.vertices) m.vertices.push_back(v + Eigen::Vector3d(0, -depth, z));
    for (const auto& t : cap.triangles) m.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  }
  m.source = "synthetic";
  return m;
}

}  // namespace myoknee::test

#include "myoknee/tissue/articular_contact.h"

#include <Eigen/Geometry>

namespace myoknee::test {

/// Central-difference stiffness of (moment, force) under X_TC ← X_TC·exp(δ), δ = (δθ, δp) in C.
template <class Eval>
tissue::Matrix6d finiteDifferenceStiffness(const Eigen::Isometry3d& X_TC, Eval eval, double h) {
  tissue::Matrix6d K;
  for (int k = 0; k < 6; ++k) {
    Eigen::Isometry3d plus = Eigen::Isometry3d::Identity(), minus = Eigen::Isometry3d::Identity();
    const Eigen::Vector3d e = Eigen::Vector3d::Unit(k % 3);
    if (k < 3) {
      plus.linear() = Eigen::AngleAxisd(h, e).toRotationMatrix();
      minus.linear() = Eigen::AngleAxisd(-h, e).toRotationMatrix();
    } else {
      plus.translation() = h * e;
      minus.translation() = -h * e;
    }
    K.col(k) = (eval(X_TC * plus) - eval(X_TC * minus)) / (2 * h);
  }
  return K;
}

/// ‖ΔK‖/‖K‖ (Frobenius) after making the units uniform: moment rows and rotation columns
/// divided by a length L (so every entry is in N/m).
inline double relativeStiffnessError(const tissue::Matrix6d& K, const tissue::Matrix6d& Kfd, double L = 0.05) {
  tissue::Matrix6d D = tissue::Matrix6d::Identity();
  D.topLeftCorner<3, 3>() /= L;
  return (D * (Kfd - K) * D).norm() / (D * K * D).norm();
}

}  // namespace myoknee::test
