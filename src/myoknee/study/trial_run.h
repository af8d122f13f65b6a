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

#include "myoknee/io/table.h"
#include "myoknee/io/score_table.h"
#include "myoknee/study/study_spec.h"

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
};

/// Runs `variant` on `trial` of `subject`. Throws InputError for bad input (nothing is returned).
TrialRunResult runTrialVariant(const SubjectSpec& subject, const TrialSpec& trial, const VariantSpec& variant);

/// runTrialVariant, with an error (InputError or another exception) turned into a "failed" result.
TrialRunResult runTrialVariantCatching(const SubjectSpec& subject, const TrialSpec& trial, const VariantSpec& variant);

/// Writes the result folder <folder>: the tables (.sto), scores.csv (this run's rows), run.txt
/// (status, frames, unconverged, message) and log.txt (warnings), first into a temporary sibling
/// folder, then renamed into place: the folder exists complete or not at all. An existing folder
/// is replaced. Throws InputError when the folder cannot be written.
void writeTrialResult(const TrialRunResult& result, const std::string& folder);

/// Reads back run.txt and scores.csv of a committed result folder (for --resume and --merge).
TrialRunResult readTrialResult(const std::string& folder);

}  // namespace myoknee::study
