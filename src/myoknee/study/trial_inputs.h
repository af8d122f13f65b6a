// A trial's files, read and checked once before anything is computed (a run reads its inputs
// first, then computes, then writes), and the stages that turn them into what the solvers take:
//
//   TrialSpec (+ the subject's EMG map) ─► readTrialFiles ─► TrialFiles (every file of the trial, parsed)
//   TrialFiles + Model ─► trialCoordinates (the file, or IK of the .c3d's markers)
//                      ─► trialLoads (ExternalLoads, or the .c3d's plates on the feet they load)
//                      ─► trialExcitations (per-muscle EMG: envelopes .sto, or raw .c3d channels)
//                      ─► trialWindow (start/end, or the .c3d's gait events)
#pragma once

#include "myoknee/io/c3d.h"
#include "myoknee/io/emg_map.h"
#include "myoknee/io/external_loads.h"
#include "myoknee/io/ik_settings.h"
#include "myoknee/io/table.h"
#include "myoknee/mechanics/external_loads.h"
#include "myoknee/model/model.h"
#include "myoknee/study/study_spec.h"

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace myoknee::study {

/// Every file of one trial, as read.
struct TrialFiles {
  std::optional<io::Table> coordinates;           ///< the coordinates file (absent for a .c3d trial: IK of its markers)
  std::optional<io::C3dFile> c3d;                 ///< the trial's .c3d (markers, plates, events, analog EMG)
  std::optional<io::C3dFile> emgC3d;              ///< a .c3d given as the EMG (raw analog channels; its events)
  std::optional<io::IKTaskSet> ikTasks;
  std::optional<io::ExternalLoads> externalLoads;  ///< the ExternalLoads .xml and its data
  std::optional<io::Table> emgEnvelopes;          ///< an EMG envelopes .sto
  std::optional<io::EmgMap> emgMap;               ///< the subject's channel → muscle map (when the EMG is read)
  std::optional<io::Table> contactReference;      ///< the in vivo contact force
  std::vector<std::string> warnings;              ///< the readers' notes

  /// The .c3d holding the trial's EMG and gait events (the EMG .c3d, else the trial's), or null.
  const io::C3dFile* eventsC3d() const;
};

/// Whether the trial has EMG: an emg file, or a c3d trial of a subject with an EMG map.
bool trialHasEmg(const SubjectSpec& subject, const TrialSpec& trial);

/// Reads every file of `trial` (the EMG and the subject's map only when `emg`). Throws InputError
/// naming the file for anything unreadable; nothing is computed.
TrialFiles readTrialFiles(const SubjectSpec& subject, const TrialSpec& trial, bool emg);

/// The trial's coordinates: its coordinates file, or (a c3d trial) IK of the .c3d's markers on
/// `model` over every marker frame (rotational coordinates in degrees, t = 0 at the first frame;
/// unconverged frames counted in the warnings).
io::Table trialCoordinates(const TrialSpec& trial, const TrialFiles& files, const model::Model& model,
                           std::vector<std::string>& warnings);

/// The trial's external loads (null without an ExternalLoads file or force plates). A c3d trial's:
/// its plates (io::calcForcePlateLoads, unloaded samples zero) applied to the feet they load
/// (io::assignPlatesToFeet, |F| > 10 N; plateFeet overrides), each assignment in the warnings.
std::unique_ptr<mechanics::ExternalLoadSet> trialLoads(const TrialSpec& trial, const TrialFiles& files, const model::Model& model,
                                                       std::vector<std::string>& warnings);

/// The trial's per-muscle EMG excitations (time + one column per mapped muscle of `model`): raw
/// .c3d analog channels through signal::calcExcitations (t = 0 at c3d_frame_at_zero), or an
/// envelope .sto through the map, checked by io::muscleExcitations. Needs files read with emg.
io::Table trialExcitations(const TrialSpec& trial, const TrialFiles& files, const model::Model& model,
                           std::vector<std::string>& warnings);

/// The analysed window [s, in the coordinates' time]: start/end as given, else the window (stance |
/// cycle of the side of the subject's knee_joint, the window_index-th within the coordinates or the
/// one at window_at) from the .c3d's gait events (event times mapped with c3d_frame_at_zero) or, for a
/// trial without a .c3d, from the force plates of its ExternalLoads (mechanics/gait_events.h), else
/// the coordinates' range. Throws InputError naming the file when the events are missing or lie
/// outside the coordinates.
std::pair<double, double> trialWindow(const SubjectSpec& subject, const TrialSpec& trial, const TrialFiles& files,
                                      const io::Table& coordinates);

/// A gait-event window (trial.window set) of a trial with EMG, cut to the frames its EMG covers:
/// [max(start, t_first + frameStep), min(end, t_last + delay)] (mechanics::prepareTrial holds the
/// first sample for the delay before it; `frameStep`, the coordinates' sampling interval, because a
/// solver's first frame is the row at or before the start, as OpenSim's tools take it; 0 for frames
/// at explicit times from the start, as COMAK's `step`), so every variant of the trial, with EMG or scored against it, runs
/// and is scored on the same frames (e.g. DM's overground EMG starts at the 120 Hz frame of the
/// right heel strike, up to a frame after the plate's 15 N crossing). A note goes to `warnings`
/// when it cuts. start/end given on the trial are left as they are (prepareTrial then names EMG
/// that does not cover them).
std::pair<double, double> emgCoveredWindow(const TrialSpec& trial, std::pair<double, double> window, const io::Table& excitations,
                                           double delay, double frameStep, std::vector<std::string>& warnings);

/// The mean sampling interval of a coordinates table [s] (0 with fewer than two rows).
double frameStep(const io::Table& coordinates);

}  // namespace myoknee::study
