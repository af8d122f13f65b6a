#include "myoknee/model/mesh_bvh.h"

#include <embree3/rtcore.h>

#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>

namespace myoknee::model {
namespace {

/// One Embree device for the process (devices are heavy; scenes on it are independent).
RTCDevice sharedDevice() {
  static std::once_flag once;
  static RTCDevice device = nullptr;
  std::call_once(once, [] {
    device = rtcNewDevice("threads=1");
    if (!device) throw std::runtime_error("Embree: rtcNewDevice failed");
  });
  return device;
}

}  // namespace

bool intersectTriangle(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, const Eigen::Vector3d& v0,
                       const Eigen::Vector3d& v1, const Eigen::Vector3d& v2, double slack, RayHit& hit) {
  const Eigen::Vector3d e1 = v1 - v0, e2 = v2 - v0;
  const Eigen::Vector3d pv = direction.cross(e2);
  const double det = e1.dot(pv);
  const double scale = e1.squaredNorm() + e2.squaredNorm();
  if (!(std::abs(det) > 1e-14 * scale * direction.norm())) return false;
  const double inv = 1.0 / det;
  const Eigen::Vector3d tv = origin - v0;
  const double u = tv.dot(pv) * inv;
  if (u < -slack || u > 1 + slack) return false;
  const Eigen::Vector3d qv = tv.cross(e1);
  const double v = direction.dot(qv) * inv;
  if (v < -slack || u + v > 1 + slack) return false;
  hit.distance = e2.dot(qv) * inv;
  hit.u = u;
  hit.v = v;
  return true;
}

struct MeshBvh::Impl {
  RTCScene scene = nullptr;
};

MeshBvh::MeshBvh(const std::vector<Eigen::Vector3d>& vertices, const std::vector<std::array<int, 3>>& triangles)
    : impl_(std::make_unique<Impl>()) {
  RTCDevice device = sharedDevice();
  impl_->scene = rtcNewScene(device);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
  RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vb = static_cast<float*>(
      rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), vertices.size()));
  for (size_t i = 0; i < vertices.size(); ++i)
    for (int k = 0; k < 3; ++k) vb[3 * i + k] = static_cast<float>(vertices[i][k]);
  auto* ib = static_cast<unsigned*>(
      rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), triangles.size()));
  for (size_t i = 0; i < triangles.size(); ++i)
    for (int k = 0; k < 3; ++k) ib[3 * i + k] = static_cast<unsigned>(triangles[i][k]);
  rtcCommitGeometry(geom);
  rtcAttachGeometry(impl_->scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(impl_->scene);
}

MeshBvh::~MeshBvh() {
  if (impl_ && impl_->scene) rtcReleaseScene(impl_->scene);
}

bool MeshBvh::intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double tnear, double tfar,
                        RayHit& hit) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  rh.ray.org_x = static_cast<float>(origin[0]);
  rh.ray.org_y = static_cast<float>(origin[1]);
  rh.ray.org_z = static_cast<float>(origin[2]);
  rh.ray.dir_x = static_cast<float>(direction[0]);
  rh.ray.dir_y = static_cast<float>(direction[1]);
  rh.ray.dir_z = static_cast<float>(direction[2]);
  rh.ray.tnear = static_cast<float>(tnear);
  rh.ray.tfar = static_cast<float>(tfar);
  rh.ray.time = 0;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
  hit.triangle = static_cast<int>(rh.hit.primID);
  hit.distance = rh.ray.tfar;
  hit.u = rh.hit.u;
  hit.v = rh.hit.v;
  return true;
}

void MeshBvh::intersectMany(int n, const Eigen::Vector3d* origin, const Eigen::Vector3d* direction, double tnear,
                            double tfar, RayHit* hits, bool* found) const {
  if (n <= 0) return;
  if (n > kMaxRays) throw std::logic_error("MeshBvh::intersectMany: more than kMaxRays rays");
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  RTCRayHit rh[kMaxRays];
  for (int k = 0; k < n; ++k) {
    RTCRayHit& r = rh[k];
    r.ray.org_x = static_cast<float>(origin[k][0]);
    r.ray.org_y = static_cast<float>(origin[k][1]);
    r.ray.org_z = static_cast<float>(origin[k][2]);
    r.ray.dir_x = static_cast<float>(direction[k][0]);
    r.ray.dir_y = static_cast<float>(direction[k][1]);
    r.ray.dir_z = static_cast<float>(direction[k][2]);
    r.ray.tnear = static_cast<float>(tnear);
    r.ray.tfar = static_cast<float>(tfar);
    r.ray.time = 0;
    r.ray.mask = 0xFFFFFFFFu;
    r.ray.id = static_cast<unsigned>(k);
    r.ray.flags = 0;
    r.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    r.hit.primID = RTC_INVALID_GEOMETRY_ID;
    r.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  }
  rtcIntersect1M(impl_->scene, &context, rh, static_cast<unsigned>(n), sizeof(RTCRayHit));
  for (int k = 0; k < n; ++k) {
    found[k] = rh[k].hit.geomID != RTC_INVALID_GEOMETRY_ID;
    if (!found[k]) continue;
    hits[k].triangle = static_cast<int>(rh[k].hit.primID);
    hits[k].distance = rh[k].ray.tfar;
    hits[k].u = rh[k].hit.u;
    hits[k].v = rh[k].hit.v;
  }
}

}  // namespace myoknee::model
