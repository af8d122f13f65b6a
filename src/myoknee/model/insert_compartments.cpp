// The compartments of a tibial insert by its dwell points (insert_compartments.h).
#include "myoknee/model/insert_compartments.h"

#include "myoknee/model/knee_side.h"
#include "myoknee/model/model.h"

#include <algorithm>
#include <limits>
#include <optional>

namespace myoknee::model {

namespace {

// Dwell point of the centres on one side (sign of (c − p)·n equal to `side`): the mean of those
// within `band` of the side's lowest height along u. False when the side is empty.
bool dwell(const std::vector<Eigen::Vector3d>& centers, const Eigen::Vector3d& u, const Eigen::Vector3d& p, const Eigen::Vector3d& n,
           double side, double band, Eigen::Vector3d& out) {
  double lowest = std::numeric_limits<double>::infinity();
  for (const auto& c : centers)
    if (side * (c - p).dot(n) >= 0) lowest = std::min(lowest, c.dot(u));
  if (!(lowest < std::numeric_limits<double>::infinity())) return false;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int count = 0;
  for (const auto& c : centers)
    if (side * (c - p).dot(n) >= 0 && c.dot(u) <= lowest + band) sum += c, ++count;
  out = sum / count;
  return true;
}

}  // namespace

InsertCompartments splitInsertCompartments(const std::vector<Eigen::Vector3d>& centers, const Eigen::Vector3d& up,
                                           const Eigen::Vector3d& medial, double dwellBand) {
  InsertCompartments out;
  out.compartment.assign(centers.size(), kNoCompartment);
  if (centers.empty() || !(up.norm() > 0) || !(medial.norm() > 0)) return out;
  const Eigen::Vector3d u = up.normalized();
  Eigen::Vector3d n = (medial - medial.dot(u) * u);
  if (!(n.norm() > 0)) return out;
  n.normalize();
  // First halving: the middle of the centres' medial extent.
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& c : centers) lo = std::min(lo, c.dot(n)), hi = std::max(hi, c.dot(n));
  Eigen::Vector3d p = 0.5 * (lo + hi) * n;
  for (int pass = 0; pass < 2; ++pass) {
    Eigen::Vector3d m, l;
    if (!dwell(centers, u, p, n, 1, dwellBand, m) || !dwell(centers, u, p, n, -1, dwellBand, l)) return out;
    Eigen::Vector3d d = m - l;
    d -= d.dot(u) * u;
    if (!(d.norm() > 0)) return out;
    out.medialDwell = m;
    out.lateralDwell = l;
    p = 0.5 * (m + l);
    n = d.normalized();
  }
  out.found = true;
  out.planePoint = p;
  out.planeNormal = n;
  for (size_t i = 0; i < centers.size(); ++i)
    out.compartment[i] = (centers[i] - p).dot(n) >= 0 ? kMedialCompartment : kLateralCompartment;
  return out;
}

InsertCompartments tibialInsertCompartments(const Model& model, int contactMesh) {
  const ContactMeshOnBody& m = model.contactMeshes()[static_cast<size_t>(contactMesh)];
  const std::string& body = model.body(m.body).name;
  const std::optional<KneeSide> side = sideOfName(body);
  if (body.rfind("tibia", 0) != 0 || !side) return {};
  const bool right = *side == KneeSide::Right;
  // Up: the articular surface's area-weighted mean normal (the insert's own axis; the tibia's y can
  // be degrees off it, which moves the lowest point of a shallow dish far), turned to the tibia's
  // proximal side. Medial: the tibia's medial side.
  const SimTK::Rotation R_MB = ~m.X_BM.R();
  const SimTK::Vec3 y = R_MB * SimTK::Vec3(0, 1, 0), medial = R_MB * SimTK::Vec3(0, 0, right ? -1 : 1);
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  for (int i = 0; i < m.mesh.numTriangles(); ++i) up += m.mesh.areas[static_cast<size_t>(i)] * m.mesh.normals[static_cast<size_t>(i)];
  if (up.dot(Eigen::Vector3d(y[0], y[1], y[2])) < 0) up = -up;
  return splitInsertCompartments(m.mesh.centers, up, {medial[0], medial[1], medial[2]});
}

}  // namespace myoknee::model
