// One trial × one model variant of a study, from the trial's files to every output and its scores
// (the glue `myoknee run` and `myoknee study` share):
//
//   model (+ reserves) ─► compile (with contact for COMAK)
//   coordinates, ExternalLoads (+ GRF data) ─► the window: the trial's start/end, else the coordinates' range
//   EMG: envelopes .sto, or raw .c3d analog channels (signal::calcExcitations; t = 0 at c3d_frame_at_zero)
//        ─► per-muscle excitations through the subject's map (a channel may feed several muscles)
//   solver of the variant: static optimisation | EMG-assisted | COMAK (plain or EMG-assisted)
//   SO / EMG-assisted forces (the muscles not solved carry 0) ─► joint reaction at the knee ─► Winby split
//   COMAK ─► articular contact at the solved kinematics (total; medial/lateral: the tibial regions)
//   scores (study/score.h): excitation vs EMG ẽ(t − d) at the frames, muscle moments vs inverse
//   dynamics, contact force vs the in vivo reference (whole window, first and second peak)
//
// Nothing is written here: writeTrialResult commits a result folder as a unit.
#pragma once

#include "myoknee/io/ceinms.h"
#include "myoknee/io/table.h"
#include "myoknee/io/score_table.h"
#include "myoknee/mechanics/external_loads.h"
#include "myoknee/model/spec.h"
#include "myoknee/study/study_spec.h"

#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace myoknee::study {

/// What one run produced. status: "ok", "unconverged" (every frame written, some not converged:
/// see the convergence table), or "failed" (message says why; no tables, no scores).
struct TrialRunResult {
  std::string subject, trial, variant;
  std::string status = "failed";
  std::string message;
  int frames = 0, unconverged = 0;
  std::vector<io::ScoreRow> scores;
  std::vector<std::pair<std::string, io::Table>> tables;  ///< file name in the result folder → table
  std::vector<std::string> warnings;
  /// The myoknee version that wrote the result folder (run.txt's myoknee_version; readTrialResult
  /// fills it, "" for a folder written before versions were recorded): runs.csv names it per run, so
  /// a study resumed with a newer build says which runs came from which.
  std::string version;
};

/// Sets each calibrated muscle's F0·s, l0 and lts in `spec` (a calibrated COMAK run; EMG-assisted
/// runs take the calibrated subject whole). Throws InputError naming the model for a muscle it lacks.
void applyCalibratedMuscles(const std::vector<io::CeinmsMtuSpec>& calibrated, model::ModelSpec& spec);

/// Runs `variant` on `trial` of `subject`. A calibrated variant takes the subject's calibrated
/// muscles (`calibrated`, a CEINMS subject, study/subject_calibration.h; InputError when null). A COMAK variant with a
/// COMAKTool settings file (VariantSpec::comakTool) runs with its settings mapped by
/// solve::mapComakToolSettings, the attributes written on the variant over them, and the file's
/// reserves where the subject has none; the warnings name what of the file is not used. COMAK's tables
/// include solution_kinematics.sto (every coordinate, the secondary ones solved; degrees). Throws InputError for
/// bad input (nothing is returned).
TrialRunResult runTrialVariant(const SubjectSpec& subject, const TrialSpec& trial, const VariantSpec& variant,
                               const io::CeinmsSubject* calibrated = nullptr);

/// A "failed" result of the run with `message` on one line (run.txt's message= field).
TrialRunResult failedTrialRun(const SubjectSpec& subject, const TrialSpec& trial, const VariantSpec& variant, std::string message);

/// runTrialVariant, with an error (InputError or another exception) turned into a "failed" result.
TrialRunResult runTrialVariantCatching(const SubjectSpec& subject, const TrialSpec& trial, const VariantSpec& variant,
                                       const io::CeinmsSubject* calibrated = nullptr);

/// Writes the result folder <folder>: the tables (.sto), scores.csv (this run's rows), run.txt
/// (status, frames, unconverged, message) and log.txt (warnings), first into a temporary sibling
/// folder, then renamed into place: the folder exists complete or not at all. An existing folder
/// is replaced. Throws InputError when the folder cannot be written.
void writeTrialResult(const TrialRunResult& result, const std::string& folder);

/// Reads back run.txt and scores.csv of a committed result folder (for --resume and --merge).
TrialRunResult readTrialResult(const std::string& folder);

}  // namespace myoknee::study
