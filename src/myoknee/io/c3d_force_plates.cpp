// Force-plate equations (see c3d_force_plates.h for the formulas and their sources).
#include "myoknee/io/c3d_force_plates.h"

#include "myoknee/error.h"

#include <Eigen/Geometry>
#include <fmt/format.h>

#include <cmath>
#include <limits>

namespace myoknee::io {

PlateSurfaceLoad calcPlateSurfaceLoad(const Eigen::Vector3d& force, const Eigen::Vector3d& momentAtOrigin,
                                      const Eigen::Vector3d& origin, double fzThreshold) {
  PlateSurfaceLoad l;
  l.force = force;
  l.moment = momentAtOrigin - origin.cross(force);
  l.loaded = std::abs(force.z()) >= fzThreshold && force.z() != 0.0;
  if (!l.loaded) return l;
  l.copX = -l.moment.y() / force.z();
  l.copY = l.moment.x() / force.z();
  l.freeMoment = l.moment.z() - (l.copX * force.y() - l.copY * force.x());
  return l;
}

Eigen::Matrix3d calcPlateRotation(const Eigen::Matrix<double, 3, 4>& c) {
  const Eigen::Vector3d x = (c.col(0) + c.col(3) - c.col(1) - c.col(2)).normalized();
  Eigen::Vector3d y = c.col(0) + c.col(1) - c.col(2) - c.col(3);
  y = (y - y.dot(x) * x).normalized();
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = y;
  R.col(2) = x.cross(y);
  return R;
}

std::vector<ForcePlateLoads> calcForcePlateLoads(const C3dFile& file, const ForcePlateOptions& options) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Eigen::Index n = file.analog.rows();
  std::vector<ForcePlateLoads> out;
  for (std::size_t p = 0; p < file.plates.size(); ++p) {
    const C3dForcePlate& plate = file.plates[p];
    ForcePlateLoads L;
    L.R_LP = calcPlateRotation(plate.corners);
    L.centre = plate.corners.rowwise().mean();
    if (!L.R_LP.allFinite())
      throw InputError(inputMessage(file.source, fmt::format("FORCE_PLATFORM:CORNERS(plate {})", p + 1), "corners do not span a plane"));
    L.force.resize(n, 3);
    L.cop.resize(n, 3);
    L.freeMoment.resize(n, 3);
    const Eigen::Vector3d r = plate.type == 3 ? Eigen::Vector3d(0, 0, plate.origin.z()) : plate.origin;
    const double a = plate.origin.x(), b = plate.origin.y();
    Eigen::Matrix<double, 8, 1> v;
    const double sign = options.negate ? -1.0 : 1.0;
    for (Eigen::Index s = 0; s < n; ++s) {
      for (std::size_t c = 0; c < plate.channels.size(); ++c) v[c] = file.analog(s, plate.channels[c]);
      Eigen::Vector3d F, M;
      PlateSurfaceLoad l;
      if (plate.type == 1) {
        // Fx, Fy, Fz, COPx, COPy, Tz: the COP and free moment come measured.
        l.force = v.head<3>();
        l.loaded = std::abs(l.force.z()) >= options.fzThreshold && l.force.z() != 0.0;
        l.copX = l.loaded ? v[3] : 0.0;
        l.copY = l.loaded ? v[4] : 0.0;
        l.freeMoment = l.loaded ? v[5] : 0.0;
      } else {
        if (plate.type == 2) {
          F = v.head<3>();
          M = v.segment<3>(3);
        } else if (plate.type == 4) {
          const Eigen::Matrix<double, 6, 1> w = plate.calMatrix * v.head<6>();
          F = w.head<3>();
          M = w.tail<3>();
        } else {
          // Type 3 (Kistler): fx12, fx34, fy14, fy23, fz1, fz2, fz3, fz4 with sensor offsets a, b.
          F = Eigen::Vector3d(v[0] + v[1], v[2] + v[3], v[4] + v[5] + v[6] + v[7]);
          M = Eigen::Vector3d(b * (v[4] + v[5] - v[6] - v[7]), a * (-v[4] + v[5] + v[6] - v[7]),
                              b * (-v[0] + v[1]) + a * (v[2] - v[3]));
        }
        l = calcPlateSurfaceLoad(F, M, r, options.fzThreshold);
      }
      // An unloaded sample in Zero mode is all zeros: no noise force at a COP of (0, 0, 0).
      if (!l.loaded && options.unloaded == CopWhenUnloaded::Zero) l.force.setZero(), l.freeMoment = 0;
      L.force.row(s) = sign * (L.R_LP * l.force).transpose();
      if (l.loaded) {
        L.cop.row(s) = (L.centre + L.R_LP * Eigen::Vector3d(l.copX, l.copY, 0)).transpose();
      } else if (options.unloaded == CopWhenUnloaded::Centre) {
        L.cop.row(s) = L.centre.transpose();
      } else {
        L.cop.row(s).setConstant(options.unloaded == CopWhenUnloaded::NaN ? nan : 0.0);
      }
      L.freeMoment.row(s) = sign * (L.R_LP.col(2) * l.freeMoment).transpose();
    }
    out.push_back(std::move(L));
  }
  return out;
}

}  // namespace myoknee::io
