// Exports of a C3D file to the project's tables: markers (.trc), ground reaction forces (.mot
// with OpenSim's column names) and analog/EMG channels (.sto).
#pragma once

#include "myoknee/io/c3d.h"
#include "myoknee/io/c3d_force_plates.h"
#include "myoknee/io/table.h"
#include "myoknee/io/trc.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace myoknee::io {

/// Rotation R_OL from the C3D lab frame L to an output frame O (p_O = R_OL · p_L), from a spec:
/// "none"; "yup" (OpenSim Y up from a Z-up lab with X forward: X_O = x, Y_O = z, Z_O = −y, a
/// rotation of −90° about x); or three signed lab axes naming each output axis, e.g. "x,z,-y" or
/// "-y,z,-x". Throws InputError unless the result is a proper rotation.
Eigen::Matrix3d parseAxisRotation(const std::string& spec);

/// Factor from POINT:UNITS (mm, cm, m; empty means mm) to metres. Throws InputError otherwise.
double c3dUnitsToMetres(const C3dFile& file);

/// Markers in metres in the output frame; time t = (frame − first frame) / point rate, so t = 0
/// is the file's first frame. Invalid samples are NaN.
MarkerTable c3dMarkerTable(const C3dFile& file, const Eigen::Matrix3d& R_OL);

/// Ground reaction forces with the column names of OpenSim GRF files, plates numbered from 1:
/// for each plate `N_ground_force_v{x,y,z}` (N) and `N_ground_force_p{x,y,z}` (m), then for each
/// plate `N_ground_torque_{x,y,z}` (the free moment, N·m); one row per analog sample, t = 0 at
/// the first frame. Forces are the reaction on the subject, expressed in the output frame.
Table c3dGrfTable(const C3dFile& file, const std::vector<ForcePlateLoads>& plates, const Eigen::Matrix3d& R_OL);

/// Analog channels by label (all channels if `labels` is empty), scaled values (e.g. V), one row
/// per analog sample, t = 0 at the first frame. Throws InputError naming a missing label.
Table c3dAnalogTable(const C3dFile& file, const std::vector<std::string>& labels);

}  // namespace myoknee::io
