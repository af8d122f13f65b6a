// The batch: every trial × variant of a study, in parallel on the machine's cores (TBB), each
// result folder <out>/<subject>/<trial>/<variant>/ committed as a unit (study/trial_run.h), a failed
// run recorded (run.txt, runs.csv) without stopping the others, and the study tables written from
// the committed folders in the study's order — so a run resumed after a kill (--resume skips the
// committed folders) writes the same tables as an uninterrupted one.
#pragma once

#include "myoknee/study/study_spec.h"
#include "myoknee/study/trial_run.h"

#include <functional>
#include <string>
#include <vector>

namespace myoknee::study {

struct StudyTask {
  size_t subject = 0, trial = 0;
  std::string variant;
  std::string folder;  ///< <out>/<subject>/<trial>/<variant>
};

/// The files a study writes in its output folder beside the subjects' folders.
inline constexpr const char* kStudyFiles[] = {"scores.csv", "runs.csv", "study.xml", "study.txt"};

/// The study's runs in order: subjects, their trials, their variants (as in the study file).
/// Throws InputError (naming the study file) when a name cannot be a folder name
/// (io/path_names.h), a subject is named as one of kStudyFiles or a trial as a calibration folder,
/// or two runs would share a result folder (names equal but for case included), and when the
/// study runs nothing (no variant, or no trial).
std::vector<StudyTask> studyTasks(const StudySpec& spec, const std::string& out);

struct StudyProgress {
  int done = 0, total = 0;       ///< of the runs this invocation does (resumed ones excluded)
  double elapsed = 0, remaining = 0;  ///< [s]; remaining estimated from the mean time per run and the jobs
  const TrialRunResult* last = nullptr;
  double lastSeconds = 0;
};

struct StudyRunOptions {
  std::string out;
  int jobs = 0;         ///< parallel runs (0: the machine's cores)
  bool resume = false;  ///< keep committed result folders, run the rest
  /// This process runs the tasks with index % shards == shard (task order of studyTasks), so
  /// several processes — on one machine or, over a shared folder, on several (mpirun) — share a
  /// study. Each calibrates the subjects its calibrated runs need (same seed: the same result).
  int shard = 0, shards = 1;
  std::function<void(const StudyProgress&)> progress;  ///< called after each run (serialised)
  /// Called after each temperature stage of a subject's calibration: (subject, stage, evaluations, objective).
  std::function<void(const std::string&, int, long, double)> calibrationProgress;
};

struct StudySummary {
  int runs = 0, skipped = 0, ok = 0, unconverged = 0, failed = 0;
  bool tablesWritten = false;  ///< false: other shards' runs are not committed yet
};

/// Runs the study. Its settings are checked first (checkStudySettings: InputError, nothing written).
/// It takes the output folder's lock (io/folder_lock.h: a second study into the
/// folder of a running one is refused; the shards of one study share it), records the study file
/// (recordStudySource; on `resume` it must be unchanged, requireSameStudy), and creates a run's
/// folders only when its results are committed. A subject with a calibrated variant is calibrated once, into
/// <out>/<subject>/calibration/ or calibration_12dof/ (study/subject_calibration.h; read back with
/// `resume`), as a job beside the runs that do not need it (calibrations first, the 12-DoF loops
/// before the 1-DoF ones; its calibrated runs start when it is done); if that fails, its calibrated
/// runs are recorded as failed with the reason. Without `resume` the output must not hold results yet (InputError). Stale
/// temporary folders of a killed run are removed. Ends by writing the study tables when every run
/// of the study is committed (with shards: the shard that finishes last writes them; or `--merge`).
StudySummary runStudy(const StudySpec& spec, const StudyRunOptions& options);

/// Writes <out>/study.xml (a copy of the study file) and <out>/study.txt (the study file's path,
/// its data root and fingerprint): what the study runs, for --resume and the report.
void recordStudySource(const StudySpec& spec, const std::string& out);

/// Throws InputError, saying what changed (the first differing line of the study file against its
/// copy, or the data root), when the study in `out` was started from another study file than
/// `spec`'s (as recorded by recordStudySource); a folder without a record passes.
void requireSameStudy(const StudySpec& spec, const std::string& out);

/// <out>/scores.csv (every committed run's rows, in task order) and <out>/runs.csv
/// (subject,trial,variant,status,frames,unconverged,message), atomically. Throws InputError when a
/// run's folder is missing.
void writeStudyTables(const StudySpec& spec, const std::string& out);

}  // namespace myoknee::study
