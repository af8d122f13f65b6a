// Point-to-plane ICP with an optional uniform scale (mesh_icp.h).
#include "myoknee/model/mesh_icp.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace myoknee::model {

namespace {

// The pairs of `points` under T with their closest points on the target that pass the tests.
struct Pairs {
  std::vector<Eigen::Vector3d> source, target, normal;
  std::vector<double> distance;
};

void findPairs(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& normals, const MeshClosestPoint& mesh,
               const Similarity& T, const IcpOptions& o, Pairs& out) {
  out.source.clear();
  out.target.clear();
  out.normal.clear();
  out.distance.clear();
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d p = T.apply(points[i]);
    const ClosestPoint c = mesh.find(p);
    if (c.triangle < 0 || !(c.distance <= o.maxDistance)) continue;
    const Eigen::Vector3d& n = mesh.normal(c.triangle);
    if (!normals.empty() && o.minNormalCosine > -1.5 && (T.R * normals[i]).dot(n) < o.minNormalCosine) continue;
    out.source.push_back(p);
    out.target.push_back(c.point);
    out.normal.push_back(n);
    out.distance.push_back(c.distance);
  }
}

void summarise(const Pairs& p, IcpResult& r) {
  r.pairs = static_cast<int>(p.distance.size());
  double sum = 0, sum2 = 0, mx = 0;
  for (double d : p.distance) {
    sum += d;
    sum2 += d * d;
    mx = std::max(mx, d);
  }
  const double n = std::max<double>(1, static_cast<double>(p.distance.size()));
  r.meanDistance = sum / n;
  r.rmsDistance = std::sqrt(sum2 / n);
  r.maxDistance = mx;
}

// One linearised point-to-plane step about the pairs' centroid c: minimise
// Σ (n·(x + ω×(x − c) + σ(x − c) + δ − y))² over (ω, δ, σ) (σ fixed at 0 when rigid), and return
// the step as a similarity p ↦ c + (1 + σ)·Rot(ω)·(p − c) + δ.
Similarity planeStep(const Pairs& p, bool withScale) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& x : p.source) c += x;
  c /= static_cast<double>(p.source.size());
  const int n = withScale ? 7 : 6;
  Eigen::Matrix<double, 7, 7> A = Eigen::Matrix<double, 7, 7>::Zero();
  Eigen::Matrix<double, 7, 1> b = Eigen::Matrix<double, 7, 1>::Zero();
  for (size_t i = 0; i < p.source.size(); ++i) {
    const Eigen::Vector3d u = p.source[i] - c;
    Eigen::Matrix<double, 7, 1> j;
    j << u.cross(p.normal[i]), p.normal[i], p.normal[i].dot(u);
    const double r = p.normal[i].dot(p.source[i] - p.target[i]);
    A += j * j.transpose();
    b -= j * r;
  }
  // A whisper of damping keeps a symmetric surface (a sphere: rotations about its centre) solvable.
  const double damping = 1e-12 * (A.trace() / n + 1e-300);
  const Eigen::MatrixXd An = A.topLeftCorner(n, n) + damping * Eigen::MatrixXd::Identity(n, n);
  const Eigen::VectorXd x = An.ldlt().solve(b.head(n));
  const Eigen::Vector3d w = x.head<3>();
  const double angle = w.norm();
  Similarity step;
  step.R = angle > 0 ? Eigen::AngleAxisd(angle, w / angle).toRotationMatrix() : Eigen::Matrix3d::Identity();
  step.scale = withScale ? 1 + x[6] : 1.0;
  step.t = c + x.segment<3>(3) - step.scale * (step.R * c);
  return step;
}

}  // namespace

IcpResult registerPointsToMesh(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& normals,
                               const MeshClosestPoint& target, const Similarity& initial, const IcpOptions& options) {
  IcpResult r;
  r.transform = initial;
  Pairs pairs;
  for (r.iterations = 0; r.iterations < options.maxIterations; ++r.iterations) {
    findPairs(points, normals, target, r.transform, options, pairs);
    if (pairs.source.size() < 7) break;
    const Similarity step = planeStep(pairs, options.withScale);
    // The largest displacement of a point by the step.
    double moved = 0;
    for (const auto& p : pairs.source) moved = std::max(moved, (step.apply(p) - p).norm());
    r.transform = step.after(r.transform);
    if (moved < options.tolerance) {
      r.converged = true;
      ++r.iterations;
      break;
    }
  }
  findPairs(points, normals, target, r.transform, options, pairs);
  summarise(pairs, r);
  return r;
}

}  // namespace myoknee::model
