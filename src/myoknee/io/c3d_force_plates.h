// Force-plate loads from a C3D file's analog channels and FORCE_PLATFORM parameters: per analog
// sample, the ground reaction force, the centre of pressure and the free moment in the lab frame.
#pragma once

#include "myoknee/io/c3d.h"

#include <Eigen/Core>

#include <vector>

namespace myoknee::io {

/// A plate's load at one sample, in plate coordinates (z into the plate for the usual mounting),
/// with the COP on the working surface relative to its centre.
struct PlateSurfaceLoad {
  Eigen::Vector3d force;   ///< force the subject applies to the plate (N)
  Eigen::Vector3d moment;  ///< moment about the centre of the working surface (N·length unit)
  double copX = 0, copY = 0;
  double freeMoment = 0;   ///< Tz about the COP (N·length unit)
  bool loaded = false;     ///< |Fz| ≥ threshold: COP and free moment are meaningful
};

/// The standard C3D plate equations (c3d.org, FORCE_PLATFORM TYPE-2 and TYPE-4; Winter,
/// Biomechanics and Motor Control of Human Movement, 4th ed., §4.3.3):
///   M_S = M_O − r × F          (moment transferred from the plate origin O to the surface centre
///                               S; r = ORIGIN, the vector O→S in plate coordinates)
///   COP = (−M_S,y / F_z, M_S,x / F_z)   on the surface, relative to S
///   T_z = M_S,z − (x_cop F_y − y_cop F_x)   (free moment about the COP)
/// F in N, M_O in N·u, r in u (u = POINT:UNITS). Below |F_z| < fzThreshold the COP is (0, 0) and
/// T_z = 0, `loaded` false.
PlateSurfaceLoad calcPlateSurfaceLoad(const Eigen::Vector3d& force, const Eigen::Vector3d& momentAtOrigin,
                                      const Eigen::Vector3d& origin, double fzThreshold);

/// Rotation from plate to lab coordinates from CORNERS (quadrants +x+y, −x+y, −x−y, +x−y):
/// x̂ along (c1 + c4 − c2 − c3), ŷ along (c1 + c2 − c3 − c4) made orthogonal to x̂, ẑ = x̂ × ŷ.
Eigen::Matrix3d calcPlateRotation(const Eigen::Matrix<double, 3, 4>& corners);

/// What to put in the COP where |F_z| is below the threshold: the plate's surface centre (as the
/// upstream ps GRF files do), zeros (then force and free moment are zeroed too: an unloaded
/// sample is all zeros, c3d-export's default), or NaN.
enum class CopWhenUnloaded { Centre, Zero, NaN };

struct ForcePlateOptions {
  double fzThreshold = 10.0;  ///< N
  CopWhenUnloaded unloaded = CopWhenUnloaded::Centre;
  /// The channels are taken to hold the load on the subject (Vicon Nexus stores it so: in the ps
  /// files the vertical force, rotated to the lab, points up, matching ps/grf). Set `negate` for
  /// files whose channels hold the load on the plate.
  bool negate = false;
};

/// One plate's loads over the trial, one row per analog sample, in the lab (C3D point) frame.
struct ForcePlateLoads {
  Eigen::MatrixXd force;       ///< ground reaction on the subject (see ForcePlateOptions::negate), N
  Eigen::MatrixXd cop;         ///< centre of pressure, POINT:UNITS
  Eigen::MatrixXd freeMoment;  ///< free moment on the subject about the COP (along the plate normal), N·POINT:UNITS
  Eigen::Vector3d centre;      ///< centre of the working surface (lab, POINT:UNITS)
  Eigen::Matrix3d R_LP;        ///< plate → lab rotation
};

/// Loads of every plate of `file` (types 1–4), computed per analog sample. Type 3 (8 channels)
/// uses ORIGIN(1), ORIGIN(2) as the sensor offsets a, b and ORIGIN(3) as the depth; type 4
/// applies CAL_MATRIX to the six channels before the type-2 equations.
std::vector<ForcePlateLoads> calcForcePlateLoads(const C3dFile& file, const ForcePlateOptions& options = {});

}  // namespace myoknee::io
