#include "myoknee/study/study_runner.h"

#include "myoknee/error.h"
#include "myoknee/io/atomic_file.h"
#include "myoknee/io/folder_lock.h"
#include "myoknee/io/output_set.h"
#include "myoknee/io/path_names.h"
#include "myoknee/study/subject_calibration.h"

#include <fmt/format.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <deque>
#include <functional>
#include <optional>
#include <cstdint>
#include <sstream>
#include <fstream>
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

/// FNV-1a, 64 bits: a fingerprint that tells a changed study file from the one a study folder was
/// started with (not a defence against anyone forging one).
std::string fingerprint(const std::string& bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
  return fmt::format("{:016x}", h);
}

std::string readWhole(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw InputError(inputMessage(p.string(), "", "cannot be read"));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// What study.txt records: the study file, its root and its fingerprint.
std::map<std::string, std::string> sourceRecord(const StudySpec& spec, const std::string& bytes) {
  return {{"study_file", fs::absolute(spec.source).lexically_normal().string()}, {"root", spec.root}, {"fnv1a64", fingerprint(bytes)}};
}

/// The first line where two texts differ, as "line N: was '…', now '…'", and how many lines differ.
std::string firstDifference(const std::string& was, const std::string& now) {
  std::istringstream a(was), b(now);
  std::string la, lb, first;
  int line = 0, differing = 0;
  bool moreA = true, moreB = true;
  while (true) {
    moreA = static_cast<bool>(std::getline(a, la));
    moreB = static_cast<bool>(std::getline(b, lb));
    if (!moreA && !moreB) break;
    ++line;
    if (!moreA) la = "(end of file)";
    if (!moreB) lb = "(end of file)";
    if (la == lb) continue;
    if (differing++ == 0) {
      auto cut = [](std::string s) { return s.size() > 120 ? s.substr(0, 120) + "…" : s; };
      first = fmt::format("line {}: was '{}', now '{}'", line, cut(la), cut(lb));
    }
  }
  return fmt::format("{} ({} line{} differ)", first, differing, differing == 1 ? "" : "s");
}

}  // namespace

void recordStudySource(const StudySpec& spec, const std::string& out) {
  const std::string bytes = readWhole(spec.source);
  {
    io::AtomicFile f((fs::path(out) / "study.xml").string());
    f.stream() << bytes;
    f.commit();
  }
  io::AtomicFile f((fs::path(out) / "study.txt").string());
  for (const auto& [k, v] : sourceRecord(spec, bytes)) f.stream() << k << "=" << v << "\n";
  f.commit();
}

void requireSameStudy(const StudySpec& spec, const std::string& out) {
  const fs::path txt = fs::path(out) / "study.txt", copy = fs::path(out) / "study.xml";
  if (!fs::exists(txt)) return;  // a folder of an earlier version: nothing to compare (recorded now)
  std::map<std::string, std::string> was;
  std::istringstream in(readWhole(txt));
  for (std::string line; std::getline(in, line);)
    if (const auto eq = line.find('='); eq != std::string::npos) was[line.substr(0, eq)] = line.substr(eq + 1);
  const std::string bytes = readWhole(spec.source);
  const auto now = sourceRecord(spec, bytes);
  auto stop = [&](const std::string& what) {
    throw InputError(inputMessage(spec.source, "--resume", what + "; the results in " + out +
                                                               " are of that study: restore it, or start the changed study in another --out"));
  };
  if (was["fnv1a64"] != now.at("fnv1a64")) {
    const std::string diff = fs::exists(copy) ? ": " + firstDifference(readWhole(copy), bytes) : "";
    stop("the study file has changed since the study in " + out + " was started (against its copy " + copy.string() + diff + ")");
  }
  if (was["root"] != now.at("root")) stop("the study's data root was " + was["root"] + " and is now " + now.at("root"));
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

struct StudyJob {
  std::function<void()> run;
  bool calibration = false;  ///< may push the jobs it frees to the front of the queue (holding the mutex)
};

/// Runs the jobs of `queue` on `threads` threads (this one and threads − 1 more), each taking the
/// front job; a thread finding the queue empty while a calibration is under way waits for the
/// jobs it frees. `m` guards the queue (jobs take it to push). Plain threads, not TBB tasks: with a
/// tbb::task_group on an arena of 2, the thread done with one subject's calibration and its runs
/// stayed idle while the other subject calibrated, the ready runs waiting (the example study, and
/// the short one of its test, on 2 cores). Rethrows the first exception of a job once the running
/// jobs are done; no job starts after it.
void runJobQueue(std::deque<StudyJob>& queue, std::mutex& m, int threads) {
  int calibrating = 0;
  std::condition_variable changed;
  std::exception_ptr error;
  auto worker = [&] {
    std::unique_lock<std::mutex> lock(m);
    for (;;) {
      changed.wait(lock, [&] { return error || !queue.empty() || calibrating == 0; });
      if (error || queue.empty()) return;
      StudyJob job = std::move(queue.front());
      queue.pop_front();
      calibrating += job.calibration;
      lock.unlock();
      std::exception_ptr failed;
      try {
        job.run();
      } catch (...) {
        failed = std::current_exception();
      }
      lock.lock();
      calibrating -= job.calibration;
      if (failed && !error) error = failed;
      changed.notify_all();
    }
  };
  std::vector<std::thread> pool;
  for (int i = 1; i < threads; ++i) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

/// The study's calibrations (once per subject and kind: the 1-DoF calibration of its EMG-assisted
/// variants in <subject>/calibration, the loop with the 12-DoF knee of its COMAK variants in
/// <subject>/calibration_12dof) and its runs `todo`, as jobs on `jobs` threads taking the front of
/// one queue. A run that needs no calibration is ready at once; a calibrated run becomes ready when
/// its calibration is done (or read back on `resume`). Calibrations start first (the 12-DoF loop,
/// the longest, before the 1-DoF ones), then the runs in study order; the runs a calibration frees
/// go before the runs still waiting. A calibration that fails makes its runs failed with the
/// reason. Counts the runs into `sum`; rethrows the first exception a run throws (e.g. a write that
/// fails) once the running jobs are done, and starts no job after it.
void runTasks(const StudySpec& spec, const StudyRunOptions& options, const std::vector<StudyTask>& tasks, const std::vector<size_t>& todo,
              StudySummary& sum) {
  using CalibrationKey = std::pair<size_t, bool>;  // subject, 12-DoF
  auto keyOf = [&](const StudyTask& task, const VariantSpec& v) { return CalibrationKey{task.subject, v.solver == Solver::Comak}; };
  struct Calibration {
    CalibrationKey key;
    const VariantSpec* variant = nullptr;
    std::string folder;
    std::vector<size_t> runs;  ///< indices into todo
  };
  std::mutex m;  // guards the job queue, the calibration maps, sum, progress and the progress callbacks
  std::map<CalibrationKey, io::CeinmsSubject> calibrated;
  std::map<CalibrationKey, std::string> calibrationFailed;
  std::vector<Calibration> calibrations;
  std::vector<size_t> ready;
  for (size_t k = 0; k < todo.size(); ++k) {
    const StudyTask& task = tasks[todo[k]];
    const VariantSpec& v = spec.variant(task.variant);
    const CalibrationKey key = keyOf(task, v);
    if (!v.calibrated || calibrated.count(key) || calibrationFailed.count(key)) {
      ready.push_back(k);
      continue;
    }
    auto waiting = std::find_if(calibrations.begin(), calibrations.end(), [&](const Calibration& c) { return c.key == key; });
    if (waiting != calibrations.end()) {
      waiting->runs.push_back(k);
      continue;
    }
    const SubjectSpec& subject = spec.subjects[task.subject];
    const std::string name = key.second ? "calibration_12dof" : "calibration";
    const std::string folder = (fs::path(options.out) / subject.name / name).string();
    if (options.shards == 1 && fs::is_directory(fs::path(folder).parent_path())) {  // a killed run's temporary (other shards may be writing theirs)
      std::error_code ec;
      for (const auto& e : fs::directory_iterator(fs::path(folder).parent_path()))
        if (e.path().filename().string().rfind(name + ".tmp-", 0) == 0) fs::remove_all(e.path(), ec);
    }
    if (options.resume && fs::exists(fs::path(folder) / "calibrated_subject.xml")) {
      try {
        calibrated[key] = readSubjectCalibration(folder);
      } catch (const std::exception& e) {
        calibrationFailed[key] = std::string("calibration failed: ") + e.what();
      }
      ready.push_back(k);
      continue;
    }
    calibrations.push_back({key, &v, folder, {k}});
  }
  std::stable_sort(calibrations.begin(), calibrations.end(), [](const Calibration& a, const Calibration& b) { return a.key.second > b.key.second; });

  const int jobs = options.jobs > 0 ? options.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const auto t0 = std::chrono::steady_clock::now();
  StudyProgress progress;
  progress.total = static_cast<int>(todo.size());
  auto runJob = [&](size_t k) {
    const StudyTask& task = tasks[todo[k]];
    const SubjectSpec& subject = spec.subjects[task.subject];
    const auto r0 = std::chrono::steady_clock::now();
    const VariantSpec& variant = spec.variant(task.variant);
    const CalibrationKey key = keyOf(task, variant);
    const io::CeinmsSubject* cal = nullptr;
    std::string failed;
    if (variant.calibrated) {
      std::lock_guard<std::mutex> lock(m);
      if (calibrationFailed.count(key)) failed = calibrationFailed.at(key);
      else cal = &calibrated.at(key);  // a map's elements stay where they are as others are added
    }
    const TrialRunResult r = variant.calibrated && !cal ? failedTrialRun(subject, subject.trials[task.trial], variant, failed)
                                                        : runTrialVariantCatching(subject, subject.trials[task.trial], variant, cal);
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
  };

  std::deque<StudyJob> queue;
  auto calibrationJob = [&](Calibration& c) {
    const SubjectSpec& subject = spec.subjects[c.key.first];
    std::optional<io::CeinmsSubject> result;
    std::string failure;
    try {
      SubjectCalibrationSettings cs;
      if (options.calibrationProgress)
        cs.progress = [&](int stage, long evaluations, double f) {
          std::lock_guard<std::mutex> lock(m);
          options.calibrationProgress(subject.name, stage, evaluations, f);
        };
      const SubjectCalibration sc = calibrateSubject(subject, *c.variant, cs);
      writeSubjectCalibration(sc, subject, c.folder);
      result = sc.calibrated;
    } catch (const std::exception& e) {
      failure = std::string("calibration failed: ") + e.what();
    }
    std::lock_guard<std::mutex> lock(m);
    if (result) calibrated[c.key] = std::move(*result);
    else calibrationFailed[c.key] = failure;
    for (auto k = c.runs.rbegin(); k != c.runs.rend(); ++k) queue.push_front({[&runJob, k = *k] { runJob(k); }, false});
  };
  for (Calibration& c : calibrations) queue.push_back({[&calibrationJob, &c] { calibrationJob(c); }, true});
  for (size_t k : ready) queue.push_back({[&runJob, k] { runJob(k); }, false});
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(jobs));  // the calibrations' own parallel_for
  runJobQueue(queue, m, jobs);
}

}  // namespace

StudySummary runStudy(const StudySpec& spec, const StudyRunOptions& options) {
  if (options.shards < 1 || options.shard < 0 || options.shard >= options.shards)
    throw InputError(fmt::format("shard {}/{}: expected 0 ≤ shard < shards", options.shard, options.shards));
  checkStudySettings(spec);
  const auto all = studyTasks(spec, options.out);
  std::vector<StudyTask> tasks;
  for (size_t i = 0; i < all.size(); ++i)
    if (static_cast<int>(i % static_cast<size_t>(options.shards)) == options.shard) tasks.push_back(all[i]);
  if (!options.resume) {
    if (options.shards == 1 && fs::exists(fs::path(options.out) / "scores.csv"))
      throw InputError(inputMessage(options.out, "", "holds the results of a study already (its scores.csv); choose another --out, "
                                                     "or pass --resume to continue that study"));
    for (const auto& t : tasks)
      if (fs::exists(t.folder))
        throw InputError(inputMessage(options.out, "", "holds results of a study already (" + t.folder +
                                                       "); pass --resume to continue that study, or choose another --out"));
  } else {
    requireSameStudy(spec, options.out);
  }
  io::requireWritableFolder(options.out, options.out);
  // One writer per folder (the shards of one study share it), then the study's own record of
  // what it runs: its study file's copy and fingerprint (what --resume compares).
  const io::FolderLock lock(options.out, options.shards > 1, fmt::format("shard-{}-of-{}", options.shard, options.shards));
  recordStudySource(spec, options.out);
  removeStaleTemporaries(tasks);
  std::vector<size_t> todo;
  StudySummary sum;
  for (size_t i = 0; i < tasks.size(); ++i) {
    if (options.resume && fs::exists(fs::path(tasks[i].folder) / "run.txt")) ++sum.skipped;
    else todo.push_back(i);
  }

  runTasks(spec, options, tasks, todo, sum);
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
