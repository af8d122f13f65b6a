// Exports of a C3D file to the project's tables: markers (.trc), ground reaction forces (.mot
// with OpenSim's column names) and analog/EMG channels (.sto).
#pragma once

#include "myoknee/io/c3d.h"
#include "myoknee/io/c3d_force_plates.h"
#include "myoknee/io/external_loads.h"
#include "myoknee/io/table.h"
#include "myoknee/io/trc.h"

#include <Eigen/Core>

#include <string>
#include <utility>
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
/// per analog sample, t = 0 at the first frame. Column labels are the channel labels with blanks
/// made '_' (OpenSim's Storage splits labels on blanks), listed in a comment when any changed.
/// Throws InputError naming a missing label.
Table c3dAnalogTable(const C3dFile& file, const std::vector<std::string>& labels);

/// Which foot loads a plate, from its centre of pressure and the foot markers.
struct PlateFootAssignment {
  int plate = 0;              ///< 1-based, as the GRF columns
  std::string side;           ///< "left", "right", or "" (never loaded above the threshold, or no foot markers)
  int loadedFrames = 0;       ///< point frames with |F| above the threshold
  int framesNearerOther = 0;  ///< of those, frames whose COP was nearer the other foot
  double medianDistance = 0;  ///< m: in the plate plane, COP to the assigned foot's marker centroid
  std::string note;           ///< why the plate is unassigned, or a doubt (both feet, far from the foot)
};

/// Foot markers: labels starting with L or R (a side prefix: "LHeel", "R_TOE", "l.mt5") that name
/// a part of the foot (heel, hee, toe, foot, mt, met, cal, hallux).
std::vector<std::string> footMarkers(const C3dFile& file, char side);

/// For each plate: over the point frames where it carries more than `threshold` N, the side whose
/// foot-marker centroid is nearer the COP (distance in the plate plane), by majority of frames.
std::vector<PlateFootAssignment> assignPlatesToFeet(const C3dFile& file, const std::vector<ForcePlateLoads>& plates, double threshold);

/// One plate → foot override, "N=left", "N=right" or "N=none" (N the plate, from 1). Throws
/// InputError naming `where` and the text otherwise.
std::pair<int, std::string> parsePlateFoot(const std::string& text, const std::string& where);

/// An ExternalLoads for c3dGrfTable's columns: each assigned plate applied to `leftBody` or
/// `rightBody` (force and point in ground, torque the free moment), an unassigned one disabled.
ExternalLoads externalLoadsForPlates(const std::vector<PlateFootAssignment>& plates, const std::string& leftBody,
                                     const std::string& rightBody);

}  // namespace myoknee::io
