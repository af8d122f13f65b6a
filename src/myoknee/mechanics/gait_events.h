// Gait events from the vertical ground reaction force, and the stance and cycle windows they bound.
//
// Heel strike is where the vertical force on a foot rises above a threshold, toe-off where it falls
// below it: the rule of OpenSim JAM's TKA validation (jam-resources, the GC6 DM treadmill trials:
// right gait cycles cut where the filtered vertical force of the right belt's plate rises above
// 15 N). The force of a foot is the sum of the plates applied to its body in the trial's
// ExternalLoads (OpenSim ground is Y up, so the vertical force is each force's y component).
//
// Noise: the force may hover around the threshold (chatter at a strike or a toe-off) or spike on an
// unloaded plate. A crossing counts only when the force then stays on its new side for at least
// `minDuration`; a return shorter than that is ignored. As an algorithm: each sample is loaded
// (F > threshold) or not; the maximal runs of equal samples whose duration (first sample to the
// next run's first sample; the last run: to one sample step after its last) is below
// `minDuration` are merged into their neighbours, the shortest first (ties: the earliest), until
// none is left. A run at the data's start or end obeys the same rule, so an event closer than
// `minDuration` to either end is not confirmed and not reported. Each boundary left between an
// unloaded and a loaded run is a strike (rising) or an off (falling), at the time the force crosses
// the threshold between the two samples around it (linear interpolation).
//
// Windows of a foot: stance = a strike to the next off; cycle = a strike to the next strike of the
// same foot. On a treadmill one plate per belt gives every cycle. Overground a cycle needs two
// strikes of the foot on plates (two plates applied to it), and it assumes the foot touched no floor
// between them; with one plate a foot has a stance and no cycle.
#pragma once

#include "myoknee/io/external_loads.h"

#include <Eigen/Core>

#include <limits>
#include <string>
#include <vector>

namespace myoknee::mechanics {

struct GaitEventSettings {
  double threshold = 15.0;   ///< [N] vertical force above which the foot is loaded (JAM's TKA validation: 15 N)
  double minDuration = 0.02; ///< [s] a crossing must persist this long (24 samples at 1200 Hz, 2.4 frames at 120 Hz)
};

/// One loaded phase of a foot [s]: strike NaN when it is under way at the data's start (or within
/// minDuration of it), off NaN when it is under way at the end.
struct FootContact {
  double strike = std::numeric_limits<double>::quiet_NaN();
  double off = std::numeric_limits<double>::quiet_NaN();
  double peak = 0;  ///< largest vertical force of the phase [N]
};

struct FootEvents {
  std::vector<FootContact> contacts;  ///< in time order
  double peak = 0;                    ///< largest vertical force over the data [N]
  double start = 0, end = 0;          ///< the data's first and last time [s]
  std::vector<double> strikes() const;  ///< the finite strikes, in order
  std::vector<double> offs() const;     ///< the finite offs, in order
};

/// The contacts of one foot from its vertical force `force` [N] at `time` [s] (strictly increasing,
/// same length, at least two samples), by the rule above. Throws InputError for a NaN force, sizes
/// that differ, or settings out of range (threshold finite, minDuration ≥ 0).
FootEvents detectFootContacts(const std::vector<double>& time, const Eigen::VectorXd& force, const GaitEventSettings& settings = {});

enum class GaitWindowKind { Stance, Cycle };

/// "stance" → Stance, "cycle" → Cycle; throws InputError naming `what` otherwise.
GaitWindowKind parseGaitWindowKind(const std::string& text, const std::string& what);
const char* gaitWindowName(GaitWindowKind kind);

struct GaitWindow {
  double start = 0, end = 0;  ///< [s]
};

/// The windows bounded by a foot's events (each list sorted): Stance, each strike to the first off
/// after it when that off comes before the next strike (else that stance is skipped: an event is
/// missing); Cycle, each strike to the next strike.
std::vector<GaitWindow> gaitWindows(const std::vector<double>& strikes, const std::vector<double>& offs, GaitWindowKind kind);

/// Which of the windows a trial analyses: the index-th (from 1) lying within the coordinates, or,
/// when `at` is finite, the one that contains the time `at`.
struct GaitWindowChoice {
  int index = 1;
  double at = std::numeric_limits<double>::quiet_NaN();
};

/// The chosen window of `windows` among those within [from − slack, to + slack], clamped to
/// [from, to]. Throws InputError starting with `who` (e.g. "trial og1, right foot (calcn_r)") when
/// there is none: it names the kind, the range, and the windows there are (or says that a cycle
/// needs two strikes of the foot).
GaitWindow chooseGaitWindow(const std::vector<GaitWindow>& windows, GaitWindowKind kind, const GaitWindowChoice& choice, double from,
                            double to, double slack, const std::string& who);

/// The vertical force on one foot body from an ExternalLoads as read.
struct FootForce {
  std::vector<std::string> forces;  ///< names of the ExternalForces summed
  Eigen::VectorXd vertical;         ///< [N] one value per row of loads.data
};

/// The sum of the y components (ground is Y up) of every enabled ExternalForce of `loads` applied
/// to `body`. Throws InputError naming the file when none is applied to `body` (and the bodies that
/// are named) or when one is not expressed in ground.
FootForce footVerticalForce(const io::ExternalLoads& loads, const std::string& body);

/// footVerticalForce → detectFootContacts. Throws InputError starting with `who` and naming the
/// file when the foot never loads its plates (no contact: its peak force against the threshold).
FootEvents footEventsFromLoads(const io::ExternalLoads& loads, const std::string& body, const GaitEventSettings& settings,
                               const std::string& who);

/// The chosen window of one foot from the plates of `loads` within the coordinates' [from, to]
/// (footEventsFromLoads → gaitWindows → chooseGaitWindow).
GaitWindow gaitWindowFromLoads(const io::ExternalLoads& loads, const std::string& body, GaitWindowKind kind, const GaitEventSettings& settings,
                               const GaitWindowChoice& choice, double from, double to, double slack, const std::string& who);

}  // namespace myoknee::mechanics
