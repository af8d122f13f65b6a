#include "myoknee/study/study_runner.h"

#include "myoknee/error.h"
#include "myoknee/io/atomic_file.h"
#include "myoknee/io/path_names.h"
#include "myoknee/study/subject_calibration.h"

#include <fmt/format.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <mutex>
#include <thread>

namespace myoknee::study {

namespace fs = std::filesystem;

namespace {

/// Every name that becomes a folder is one checked name (io/path_names.h), no subject is named as
/// a file the study writes beside the subjects, no trial as a subject's calibration folder, and no
/// two runs share a folder (names equal but for case included). Throws InputError naming the
/// study file.
void checkRunFolders(const StudySpec& spec, const std::vector<StudyTask>& tasks) {
  auto fail = [&](const std::string& what) { throw InputError(inputMessage(spec.source, "", what)); };
  std::map<std::string, std::string> folders;  // folderKey of subject/trial/variant → the run
  for (const StudyTask& t : tasks) {
    const SubjectSpec& sub = spec.subjects[t.subject];
    const std::string& trial = sub.trials[t.trial].name;
    for (const auto& [name, what] : {std::pair{&sub.name, "subject name"}, {&trial, "trial name"}, {&t.variant, "variant name"}})
      if (const auto m = io::pathNameMessage(*name, what); !m.empty()) fail(m);
    for (const char* f : kStudyFiles)
      if (io::folderKey(sub.name) == io::folderKey(f)) fail(fmt::format("subject name '{}' is the name of a file the study writes beside the subjects", sub.name));
    for (const char* f : {"calibration", "calibration_12dof"})
      if (io::folderKey(trial) == f) fail(fmt::format("trial name '{}' of subject {} is the name of the subject's calibration folder", trial, sub.name));
    const std::string run = sub.name + "/" + trial + "/" + t.variant;
    const auto [at, fresh] = folders.emplace(io::folderKey(run), run);
    if (!fresh) fail(fmt::format("runs {} and {} would share one result folder", at->second, run));
  }
}

}  // namespace

std::vector<StudyTask> studyTasks(const StudySpec& spec, const std::string& out) {
  std::vector<StudyTask> tasks;
  for (size_t s = 0; s < spec.subjects.size(); ++s)
    for (size_t t = 0; t < spec.subjects[s].trials.size(); ++t)
      for (const auto& v : spec.subjects[s].variants)
        tasks.push_back({s, t, v, (fs::path(out) / spec.subjects[s].name / spec.subjects[s].trials[t].name / v).string()});
  if (tasks.empty())
    throw InputError(inputMessage(spec.source, "", spec.variants.empty() ? "no <Variant>: a study runs every trial with every variant, so this one runs nothing"
                                                                         : "no <Trial> in any <Subject>: the study runs nothing"));
  checkRunFolders(spec, tasks);
  return tasks;
}

namespace {

void removeStaleTemporaries(const std::vector<StudyTask>& tasks) {
  std::error_code ec;
  for (const auto& t : tasks) {
    const fs::path dir = fs::path(t.folder).parent_path();
    if (!fs::is_directory(dir)) continue;
    const std::string stem = fs::path(t.folder).filename().string() + ".tmp-";
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().filename().string().rfind(stem, 0) == 0) fs::remove_all(e.path(), ec);
  }
}

}  // namespace

StudySummary runStudy(const StudySpec& spec, const StudyRunOptions& options) {
  if (options.shards < 1 || options.shard < 0 || options.shard >= options.shards)
    throw InputError(fmt::format("shard {}/{}: expected 0 ≤ shard < shards", options.shard, options.shards));
  const auto all = studyTasks(spec, options.out);
  std::vector<StudyTask> tasks;
  for (size_t i = 0; i < all.size(); ++i)
    if (static_cast<int>(i % static_cast<size_t>(options.shards)) == options.shard) tasks.push_back(all[i]);
  if (!options.resume) {
    if (options.shards == 1 && fs::exists(fs::path(options.out) / "scores.csv"))
      throw InputError(inputMessage(options.out, "", "a folder without study results (pass --resume to continue it)"));
    for (const auto& t : tasks)
      if (fs::exists(t.folder)) throw InputError(inputMessage(t.folder, "", "no result folder yet (pass --resume to continue the study)"));
  }
  removeStaleTemporaries(tasks);
  std::vector<size_t> todo;
  StudySummary sum;
  for (size_t i = 0; i < tasks.size(); ++i) {
    if (options.resume && fs::exists(fs::path(tasks[i].folder) / "run.txt")) ++sum.skipped;
    else todo.push_back(i);
  }
  for (const auto& t : tasks) fs::create_directories(fs::path(t.folder).parent_path());

  // Subjects with a calibrated variant still to run: calibrated first (or read back on --resume),
  // once per subject and kind: the 1-DoF calibration (EMG-assisted variants) in <subject>/calibration,
  // the loop with the 12-DoF knee (COMAK variants) in <subject>/calibration_12dof.
  using CalibrationKey = std::pair<size_t, bool>;  // subject, 12-DoF
  auto keyOf = [&](const StudyTask& task, const VariantSpec& v) { return CalibrationKey{task.subject, v.solver == Solver::Comak}; };
  std::map<CalibrationKey, std::vector<io::CeinmsMtuSpec>> calibrated;
  std::map<CalibrationKey, std::string> calibrationFailed;
  for (size_t i : todo) {
    const StudyTask& task = tasks[i];
    const VariantSpec& v = spec.variant(task.variant);
    const CalibrationKey key = keyOf(task, v);
    if (!v.calibrated || calibrated.count(key) || calibrationFailed.count(key)) continue;
    const SubjectSpec& subject = spec.subjects[task.subject];
    const std::string name = key.second ? "calibration_12dof" : "calibration";
    const std::string folder = (fs::path(options.out) / subject.name / name).string();
    if (options.shards == 1 && fs::is_directory(fs::path(folder).parent_path())) {  // a killed run's temporary (other shards may be writing theirs)
      std::error_code ec;
      for (const auto& e : fs::directory_iterator(fs::path(folder).parent_path()))
        if (e.path().filename().string().rfind(name + ".tmp-", 0) == 0) fs::remove_all(e.path(), ec);
    }
    try {
      if (options.resume && fs::exists(fs::path(folder) / "calibrated_subject.xml")) {
        calibrated[key] = readSubjectCalibration(folder);
        continue;
      }
      SubjectCalibrationSettings cs;
      if (options.calibrationProgress)
        cs.progress = [&](int stage, long evaluations, double f) { options.calibrationProgress(subject.name, stage, evaluations, f); };
      const SubjectCalibration c = calibrateSubject(subject, v, cs);
      writeSubjectCalibration(c, subject, folder);
      calibrated[key] = c.calibrated.mtus;
    } catch (const std::exception& e) {
      calibrationFailed[key] = std::string("calibration failed: ") + e.what();
    }
  }

  const int jobs = options.jobs > 0 ? options.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::mutex m;
  const auto t0 = std::chrono::steady_clock::now();
  StudyProgress progress;
  progress.total = static_cast<int>(todo.size());
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(jobs));
  tbb::task_arena arena(jobs);
  arena.execute([&] {
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, todo.size(), 1),
        [&](const tbb::blocked_range<size_t>& range) {
          for (size_t k = range.begin(); k != range.end(); ++k) {
            const StudyTask& task = tasks[todo[k]];
            const SubjectSpec& subject = spec.subjects[task.subject];
            const auto r0 = std::chrono::steady_clock::now();
            const VariantSpec& variant = spec.variant(task.variant);
            const CalibrationKey key = keyOf(task, variant);
            const TrialRunResult r =
                variant.calibrated && calibrationFailed.count(key)
                    ? failedTrialRun(subject, subject.trials[task.trial], variant, calibrationFailed.at(key))
                    : runTrialVariantCatching(subject, subject.trials[task.trial], variant, variant.calibrated ? &calibrated.at(key) : nullptr);
            writeTrialResult(r, task.folder);
            const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - r0).count();
            std::lock_guard<std::mutex> lock(m);
            ++progress.done;
            ++sum.runs;
            if (r.status == "ok") ++sum.ok;
            else if (r.status == "unconverged") ++sum.unconverged;
            else ++sum.failed;
            progress.elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            const int left = progress.total - progress.done;
            progress.remaining = progress.elapsed / progress.done * left;
            progress.last = &r;
            progress.lastSeconds = secs;
            if (options.progress) options.progress(progress);
            progress.last = nullptr;
          }
        },
        tbb::simple_partitioner());
  });
  bool complete = true;
  for (const auto& t : all) complete = complete && fs::exists(fs::path(t.folder) / "run.txt");
  if (complete) writeStudyTables(spec, options.out);
  sum.tablesWritten = complete;
  return sum;
}

void writeStudyTables(const StudySpec& spec, const std::string& out) {
  const auto tasks = studyTasks(spec, out);
  std::vector<io::ScoreRow> rows;
  std::string runs = "subject,trial,variant,status,frames,unconverged,myoknee_version,message\n";
  for (const auto& t : tasks) {
    if (!fs::exists(fs::path(t.folder) / "run.txt"))
      throw InputError(inputMessage(t.folder, "", "a committed result folder (run the study, or --resume it)"));
    const TrialRunResult r = readTrialResult(t.folder);
    rows.insert(rows.end(), r.scores.begin(), r.scores.end());
    std::string msg = r.message;
    for (auto& c : msg)
      if (c == '"') c = '\'';
    runs += fmt::format("{},{},{},{},{},{},{},\"{}\"\n", spec.subjects[t.subject].name, spec.subjects[t.subject].trials[t.trial].name,
                        t.variant, r.status, r.frames, r.unconverged, r.version, msg);
  }
  {
    io::AtomicFile f((fs::path(out) / "runs.csv").string());
    f.stream() << runs;
    f.commit();
  }
  io::writeScoreTable(io::ScoreTable{rows, ""}, (fs::path(out) / "scores.csv").string());
}

}  // namespace myoknee::study
