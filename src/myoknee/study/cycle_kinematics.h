// Kinematics over gait cycles: a run's time series (e.g. the pose of one frame in another) cut
// into the cycles of a foot, each normalised to 0–100 % of its cycle (101 points, linear
// interpolation at t = start + p/100·(end − start)), then the mean and the sample SD (n − 1) over
// the cycles at each percent point. The implant-kinematics comparison of issue 25 item 6 (OpenSim
// JAM's TKA validation cuts the DM treadmill trials' right cycles at the plate's heel strikes).
//
// The pose components are those of mechanics::poseTranslationAndXyzAngles: the child frame's origin
// in the parent [m] and the body-fixed x-y-z angles of its axes [rad]; the table (file edge) holds
// them in mm and degrees (file-formats.md, "Cycle kinematics").
#pragma once

#include "myoknee/io/table.h"
#include "myoknee/mechanics/gait_events.h"
#include "myoknee/model/data.h"
#include "myoknee/model/frame_table.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace myoknee::study {

inline constexpr int kCyclePoints = 101;  ///< 0, 1, …, 100 % of the cycle

/// Each series of a run over its cycles.
struct CycleCurves {
  std::vector<mechanics::GaitWindow> cycles;  ///< the cycles used, in time order [s]
  std::vector<Eigen::MatrixXd> perCycle;      ///< per cycle: kCyclePoints × series
  Eigen::MatrixXd mean, sd;                   ///< kCyclePoints × series; sd NaN with one cycle
};

/// `values` (rows: `time`, strictly increasing; columns: series) over each of `cycles`, normalised
/// and averaged as above. A cycle must lie within [time.front(), time.back()] (to 1e-9 s) and have
/// start < end. Throws InputError naming `source` when one does not, when there are no cycles,
/// when sizes differ or a value is not finite.
CycleCurves normaliseCycles(const std::vector<double>& time, const Eigen::MatrixXd& values,
                            const std::vector<mechanics::GaitWindow>& cycles, const std::string& source);

/// The cycles of `windows` (mechanics::gaitWindows, Cycle) lying wholly within [from, to].
std::vector<mechanics::GaitWindow> cyclesWithin(const std::vector<mechanics::GaitWindow>& windows, double from, double to);

/// The pose of `child` in `parent` at each row of `q` (rows: frames, columns: the model's
/// coordinates, SI): rows × 6 = x, y, z translation [m], then x, y, z body-fixed angles [rad]
/// (mechanics::poseTranslationAndXyzAngles). Writes data.q and data.state.
Eigen::MatrixXd calcPoseSeries(const model::Model& model, model::Data& data, const Eigen::MatrixXd& q, const model::Frame& child,
                               const model::Frame& parent);

/// The six component names, in calcPoseSeries's order: tx, ty, tz, rx, ry, rz (as --frame-pose names them).
const std::vector<std::string>& cycleKinematicsComponents();

/// The table written: the time column is `percent` (0…100), then per component `<c>_mean` and
/// `<c>_sd`, then `cycle<i>_<c>` per cycle; degrees and mm, inDegrees=yes. `poses` are the six
/// columns of calcPoseSeries (SI) normalised by normaliseCycles.
io::Table cycleKinematicsTable(const CycleCurves& poses);

/// A measured curve to compare with (e.g. fluoroscopy): kCyclePoints × 6 in SI (m, rad), the
/// component order of calcPoseSeries.
struct CycleReference {
  Eigen::MatrixXd values;
  std::string source;
};

/// Reads the reference file (file-formats.md, "Cycle kinematics reference"): a .sto/.mot whose first
/// column is `percent` (0–100) or time (one cycle from its first to its last row), and the six
/// columns tx ty tz [mm] rx ry rz [deg] (any order); interpolated linearly at 0, 1, …, 100 %. Throws
/// InputError naming the file for a missing column, a percent column outside [0, 100] or not
/// covering it (to 1e-6), or fewer than two rows.
CycleReference readCycleReference(const std::string& path);

/// RMS over the 101 points of mean − reference, per component (SI: m, rad).
Eigen::VectorXd cycleRmsDifference(const CycleCurves& poses, const CycleReference& reference);

}  // namespace myoknee::study
