// myoknee study: every trial × model variant of a study file, scored, in parallel, resumable.
// myoknee run: one trial × one variant from files given as flags (the same glue, study/trial_run.h).
#include "commands.h"

#include "myoknee/error.h"
#include "myoknee/io/c3d_export.h"
#include "myoknee/io/ceinms.h"
#include "myoknee/io/folder_lock.h"
#include "myoknee/io/study_file.h"
#include "myoknee/study/study_runner.h"
#include "myoknee/study/trial_run.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>
#include <utility>

namespace myoknee::cli {

namespace {

namespace fs = std::filesystem;

struct StudyArgs {
  std::string file, out, root, shard;
  int jobs = 0;
  bool resume = false, merge = false;
};

/// "--shard i/n", or under mpirun the process's rank and size (Open MPI's OMPI_COMM_WORLD_RANK/SIZE,
/// MPICH's PMI_RANK/PMI_SIZE), else 0/1.
std::pair<int, int> studyShard(const std::string& flag) {
  auto parse = [](const std::string& text, const std::string& what) {
    int i = -1, n = 0;
    char slash = 0, extra = 0;
    if (std::sscanf(text.c_str(), "%d%c%d%c", &i, &slash, &n, &extra) != 3 || slash != '/' || n < 1 || i < 0 || i >= n)
      throw InputError(fmt::format("{} '{}': expected i/n with 0 ≤ i < n (e.g. 0/4)", what, text));
    return std::pair<int, int>{i, n};
  };
  if (!flag.empty()) return parse(flag, "--shard");
  for (const auto& [rank, size] : {std::pair<const char*, const char*>{"OMPI_COMM_WORLD_RANK", "OMPI_COMM_WORLD_SIZE"}, {"PMI_RANK", "PMI_SIZE"}})
    if (const char* r = std::getenv(rank))
      if (const char* n = std::getenv(size)) return parse(std::string(r) + "/" + n, std::string("MPI rank/size (") + rank + ")");
  return {0, 1};
}

int runStudyCommand(const StudyArgs& a) {
  const study::StudySpec spec = io::readStudyFile(a.file, a.root);
  const auto tasks = study::studyTasks(spec, a.out);
  if (a.merge) {
    if (a.resume || !a.shard.empty()) throw InputError("--merge writes the tables of a finished study; it takes neither --resume nor --shard");
    const io::FolderLock lock(a.out);
    study::writeStudyTables(spec, a.out);
    int bad = 0;
    for (const auto& t : tasks) bad += study::readTrialResult(t.folder).status != "ok";
    spdlog::info("merged {} runs ({} not ok) into {}/scores.csv and {}/runs.csv", tasks.size(), bad, a.out, a.out);
    return bad == 0 ? 0 : 1;
  }
  const auto [shard, shards] = studyShard(a.shard);
  const auto parent = fs::absolute(a.out).parent_path();
  if (!fs::exists(parent)) throw InputError(inputMessage(a.out, "", "output folder " + parent.string() + " does not exist"));
  spdlog::info("study {}: {} subjects, {} variants, {} runs → {}", spec.name.empty() ? a.file : spec.name, spec.subjects.size(),
               spec.variants.size(), tasks.size(), a.out);
  study::StudyRunOptions o;
  o.out = a.out;
  o.jobs = a.jobs;
  o.resume = a.resume;
  o.shard = shard;
  o.shards = shards;
  if (shards > 1) spdlog::info("shard {}/{}: runs {} of every {} in study order", shard, shards, shard, shards);
  o.progress = [](const study::StudyProgress& p) {
    const auto& r = *p.last;
    const auto level = r.status == "ok" ? spdlog::level::info : spdlog::level::warn;
    spdlog::log(level, "[{}/{}] {}/{}/{}: {}{} ({:.1f} s); {:.0f} s elapsed, about {:.0f} s left", p.done, p.total, r.subject, r.trial,
                r.variant, r.status, r.message.empty() ? "" : " — " + r.message, p.lastSeconds, p.elapsed, p.remaining);
  };
  o.calibrationProgress = [](const std::string& subject, int stage, long evaluations, double f) {
    spdlog::info("calibrating {}: stage {}, {} evaluations, objective {:.6g}", subject, stage, evaluations, f);
  };
  const auto t0 = std::chrono::steady_clock::now();
  const study::StudySummary s = study::runStudy(spec, o);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  spdlog::info("{} runs in {:.1f} s ({} resumed from earlier): {} ok, {} with unconverged frames, {} failed", s.runs, secs, s.skipped, s.ok,
               s.unconverged, s.failed);
  if (s.tablesWritten) spdlog::info("wrote {}/scores.csv and {}/runs.csv", a.out, a.out);
  else spdlog::info("shard {}/{} done; the study tables are written by the last shard to finish (or myoknee study --merge)", shard, shards);
  // The exit code says whether every run of the study is ok (runs.csv says which are not). With
  // shards, only the shard that writes the tables says it; the others exit 0 once their runs are
  // done, whatever the runs' statuses: mpirun aborts every rank when one exits non-zero, and the
  // rank that would write the tables could be among them.
  if (shards > 1 && !s.tablesWritten) return 0;
  int bad = 0;
  for (const auto& t : tasks) bad += study::readTrialResult(t.folder).status != "ok";
  return bad == 0 ? 0 : 1;
}

struct RunArgs {
  std::string model, coordinates, externalLoads, grf, emg, map, reserves, solver = "so", kneeJoint, reference, alignment = "percent",
                                                                     out, variantName, calibratedSubject, window;
  std::string subjectName = "subject", trialName, muscleModel = "default";
  std::string c3d, rotate = "none", ikTasks, leftFoot = "calcn_l", rightFoot = "calcn_r";
  std::vector<std::string> plateFeet;
  std::vector<std::string> tracked, momentCoordinates, tibiofemoralContact;
  int c3dFrameAtZero = -1;
  double bodyWeight = 0, lowpass = 6, emgWeight = 0, delay = 0.015, step = 0;
  std::optional<double> start, end, windowAt, windowThreshold, windowMinDuration;
  std::optional<int> windowIndex;
  bool overwrite = false, volumeWeighted = false;
};

int runRunCommand(const RunArgs& a) {
  if (fs::exists(a.out) && !a.overwrite) throw InputError(inputMessage(a.out, "", "output exists; pass --overwrite to replace it"));
  checkOutputPath(fs::absolute(a.out).string(), true);
  study::SubjectSpec sub;
  sub.name = a.subjectName;
  sub.tibiofemoralContact = a.tibiofemoralContact;
  sub.model = a.model;
  sub.reserves = a.reserves;
  sub.emgMap = a.map;
  if (!(a.bodyWeight > 0)) throw InputError(fmt::format("--body-weight {}: expected a positive force in N", a.bodyWeight));
  sub.bodyWeight = a.bodyWeight;
  sub.kneeJoint = a.kneeJoint;
  sub.momentCoordinates = a.momentCoordinates;
  study::TrialSpec t;
  if (a.coordinates.empty() == a.c3d.empty()) throw InputError("give either --coordinates (with --external-loads, --emg) or --c3d (the whole trial)");
  if (!a.c3d.empty() && (!a.externalLoads.empty() || !a.grf.empty() || !a.emg.empty() || a.c3dFrameAtZero >= 0))
    throw InputError("--c3d holds the whole trial: --external-loads, --grf, --emg and --c3d-frame-at-zero do not go with it");
  t.name = a.trialName.empty() ? fs::path(a.c3d.empty() ? a.coordinates : a.c3d).stem().string() : a.trialName;
  t.coordinates = a.coordinates;
  t.c3d = a.c3d;
  t.c3dRotation = a.rotate;
  (void)io::parseAxisRotation(a.rotate);
  t.ikTasks = a.ikTasks;
  t.leftFootBody = a.leftFoot;
  t.rightFootBody = a.rightFoot;
  for (const auto& g : a.plateFeet) t.plateFeet.push_back(io::parsePlateFoot(g, "--plate-feet"));
  t.externalLoads = a.externalLoads;
  t.grf = a.grf;
  t.emg = a.emg;
  t.c3dFrameAtZero = a.c3dFrameAtZero;
  if (fs::path(a.emg).extension() == ".c3d" && a.c3dFrameAtZero < 0)
    throw InputError("--emg .c3d needs --c3d-frame-at-zero (the c3d frame at t = 0 of the coordinates)");
  if (!a.emg.empty() && a.map.empty()) throw InputError("--emg needs --emg-map");
  if (a.start) t.start = *a.start;
  if (a.end) t.end = *a.end;
  if (!a.window.empty()) {
    if (a.window != "stance" && a.window != "cycle") throw InputError(fmt::format("--window '{}': expected stance or cycle", a.window));
    const bool c3dEvents = fs::path(a.emg).extension() == ".c3d" || !a.c3d.empty();
    if (!c3dEvents && a.externalLoads.empty())
      throw InputError("--window takes the gait events of a .c3d (--c3d or a .c3d --emg) or the force plates of --external-loads");
    if (a.start || a.end) throw InputError("--window and --start/--end exclude each other");
    if (a.windowIndex && a.windowAt) throw InputError("--window-index and --window-at exclude each other");
    if (a.windowIndex && *a.windowIndex < 1) throw InputError(fmt::format("--window-index {}: expected a whole number ≥ 1", *a.windowIndex));
    if (c3dEvents && (a.windowThreshold || a.windowMinDuration))
      throw InputError("--window-threshold and --window-min-duration set a window from the force plates (the .c3d gives its events)");
    t.window = a.window;
    t.windowIndex = a.windowIndex.value_or(t.windowIndex);
    t.windowAt = a.windowAt.value_or(t.windowAt);
    t.windowThreshold = a.windowThreshold.value_or(t.windowThreshold);
    t.windowMinDuration = a.windowMinDuration.value_or(t.windowMinDuration);
  } else if (a.windowIndex || a.windowAt || a.windowThreshold || a.windowMinDuration) {
    throw InputError("--window-index, --window-at, --window-threshold and --window-min-duration go with --window");
  }
  if (!a.reference.empty()) {
    t.hasContactReference = true;
    t.contactReference.file = a.reference;
    if (a.alignment != "percent" && a.alignment != "time") throw InputError("--alignment: expected percent or time");
    t.contactReference.alignment = a.alignment;
  }
  study::VariantSpec v;
  v.name = a.variantName.empty() ? a.solver : a.variantName;
  if (a.solver == "so") v.solver = study::Solver::StaticOptimization;
  else if (a.solver == "emg-assisted") v.solver = study::Solver::EmgAssisted;
  else if (a.solver == "comak") v.solver = study::Solver::Comak;
  else throw InputError(fmt::format("--solver {}: expected so, emg-assisted or comak", a.solver));
  v.lowpass = a.lowpass;
  v.coordinates = a.tracked;
  v.emgWeight = a.emgWeight;
  v.electromechanicalDelay = a.delay;
  v.comakStep = a.step;
  v.volumeWeighted = a.volumeWeighted;
  if (a.muscleModel != "default" && a.muscleModel != "seed") throw InputError(fmt::format("--muscle-model {}: expected default or seed", a.muscleModel));
  v.muscleModel = a.muscleModel;
  v.activationDynamics = study::defaultActivationDynamics(v.solver, v.muscleModel, false);
  if (v.usesEmg() && (a.emg.empty() && a.c3d.empty())) throw InputError(fmt::format("--solver {} with EMG needs --emg (or --c3d) and --emg-map", a.solver));
  if (v.usesEmg() && a.map.empty()) throw InputError(fmt::format("--solver {} with EMG needs --emg-map", a.solver));
  io::CeinmsSubject calibrated;
  if (!a.calibratedSubject.empty()) {
    if (v.solver != study::Solver::EmgAssisted) throw InputError("--calibrated-subject applies to --solver emg-assisted");
    v.calibrated = true;
    calibrated = io::readCeinmsSubject(a.calibratedSubject);
  }
  const auto t0 = std::chrono::steady_clock::now();
  const study::TrialRunResult r = study::runTrialVariant(sub, t, v, v.calibrated ? &calibrated : nullptr);
  for (const auto& w : r.warnings) spdlog::warn("{}", w);
  study::writeTrialResult(r, a.out);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  spdlog::info("{}: {} frames, {} not converged; {} scores; wrote {} in {:.1f} s", v.name, r.frames, r.unconverged, r.scores.size(), a.out,
               secs);
  return r.unconverged == 0 ? 0 : 1;
}

}  // namespace

Command addStudy(CLI::App& app) {
  auto a = std::make_shared<StudyArgs>();
  Command c;
  c.app = app.add_subcommand("study", "Run every trial × model variant of a study file, scored into one tidy table (scores.csv)");
  auto* cmd = c.app;
  cmd->add_option("study", a->file, "Study file (.xml; docs/file-formats.md)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", a->out, "Output folder: scores.csv, runs.csv, <subject>/<trial>/<variant>/")->required();
  cmd->add_option("--jobs", a->jobs, "Runs in parallel (default: the machine's cores)");
  cmd->add_flag("--resume", a->resume, "Continue a study in --out: keep the committed result folders, run the rest");
  cmd->add_option("--root", a->root, "Folder the study's relative data paths are resolved against (replaces its root attribute)");
  cmd->add_option("--shard", a->shard,
                  "i/n: run the runs with index % n == i (several processes or machines sharing --out; under mpirun the rank/size by default)");
  cmd->add_flag("--merge", a->merge, "Write scores.csv and runs.csv from the committed result folders (after sharded runs)");
  c.run = [a] { return runStudyCommand(*a); };
  return c;
}

Command addRun(CLI::App& app) {
  auto a = std::make_shared<RunArgs>();
  Command c;
  c.app = app.add_subcommand("run", "One trial × one model variant: solver, joint reaction / contact, scores, in one result folder");
  auto* cmd = c.app;
  cmd->add_option("--model", a->model, "OpenSim model (.osim)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--coordinates", a->coordinates, "Coordinates (.mot/.sto); or --c3d")->check(CLI::ExistingFile);
  cmd->add_option("--c3d", a->c3d,
                  "The whole trial from one .c3d: IK of its markers, its force plates on the feet they load, EMG from its analog "
                  "channels (with --emg-map), events for --window; t = 0 at its first frame")
      ->check(CLI::ExistingFile);
  cmd->add_option("--rotate", a->rotate, "--c3d: lab axes → OpenSim's, as c3d-export (none, yup, or e.g. -x,z,y)")->capture_default_str();
  cmd->add_option("--ik-tasks", a->ikTasks, "--c3d: OpenSim IKTaskSet .xml (default: every model marker in the file, weight 1)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--plate-feet", a->plateFeet, "--c3d: plate → foot overrides, N=left|right|none (default: from the COP and the foot markers)");
  cmd->add_option("--left-foot-body", a->leftFoot, "Body the left foot's plates load (--c3d; --window from --external-loads)")->capture_default_str();
  cmd->add_option("--right-foot-body", a->rightFoot, "Body the right foot's plates load (--c3d; --window from --external-loads)")
      ->capture_default_str();
  cmd->add_option("--external-loads", a->externalLoads, "ExternalLoads .xml")->check(CLI::ExistingFile);
  cmd->add_option("--grf", a->grf, "Data file of the external loads, replacing the .xml's <datafile>")->check(CLI::ExistingFile);
  cmd->add_option("--reserves", a->reserves, "Reserve actuators (ForceSet .xml) added to the model")->check(CLI::ExistingFile);
  cmd->add_option("--emg", a->emg, "EMG: envelopes .sto (normalised) or raw analog channels of a .c3d")->check(CLI::ExistingFile);
  cmd->add_option("--emg-map", a->map, "EMG channel → muscle map .csv (emg_channel,muscle)")->check(CLI::ExistingFile);
  cmd->add_option("--c3d-frame-at-zero", a->c3dFrameAtZero, "c3d frame at t = 0 of the coordinates (a .c3d --emg)");
  cmd->add_option("--solver", a->solver, "so, emg-assisted or comak")->capture_default_str();
  cmd->add_option("--calibrated-subject", a->calibratedSubject,
                  "EMG-assisted on calibrated muscles: a CEINMS subject XML (myoknee calibrate's calibrated_subject.xml, or CEINMS's)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--variant-name", a->variantName, "Name of the variant in scores.csv (default: the solver)");
  cmd->add_option("--tracked", a->tracked, "EMG-assisted tracked / COMAK primary coordinates (default: the solver's)");
  cmd->add_option("--emg-weight", a->emgWeight, "COMAK: β of (a − e)² (> 0: EMG-assisted COMAK)");
  cmd->add_option("--delay", a->delay, "Electromechanical delay applied to the EMG (s)")->capture_default_str();
  cmd->add_option("--step", a->step, "COMAK: time between frames (s; default every coordinate row)");
  cmd->add_flag("--volume-weighted", a->volumeWeighted, "SO: Σ(Fmax·l0/mean)a²");
  cmd->add_option("--muscle-model", a->muscleModel,
                  "default (each solver's own) or seed (rigid tendon, Millard FLV, no passive force, activation dynamics)")
      ->capture_default_str();
  cmd->add_option("--lowpass", a->lowpass, "Low-pass cut-off of the coordinates in Hz (negative: none)")->capture_default_str();
  cmd->add_option("--window", a->window,
                  "stance or cycle of the side of --knee-joint: from the .c3d's gait events, else from the plates of --external-loads");
  cmd->add_option("--window-index", a->windowIndex, "--window: the N-th such window within the coordinates (default 1)");
  cmd->add_option("--window-at", a->windowAt, "--window: the one containing this time (s)");
  cmd->add_option("--window-threshold", a->windowThreshold, "--window from the plates: vertical force of a loaded foot (N; default 15)")
      ->check(finiteNumber());
  cmd->add_option("--window-min-duration", a->windowMinDuration, "--window from the plates: how long a crossing must persist (s; default 0.02)")
      ->check(nonNegativeNumber());
  cmd->add_option("--start", a->start, "First time (s; default the coordinates' first)");
  cmd->add_option("--end", a->end, "Last time (s; default the coordinates' last)");
  cmd->add_option("--body-weight", a->bodyWeight, "Body weight in N (rmse_bw, _BW columns)")->required();
  cmd->add_option("--knee-joint", a->kneeJoint, "Knee joint whose contact force is scored (e.g. walker_knee_l)")->required();
  cmd->add_option("--tibiofemoral-contact", a->tibiofemoralContact, "COMAK: the knee's contact force(s): one, or medial and lateral");
  cmd->add_option("--subject", a->subjectName, "Subject name in scores.csv")->capture_default_str();
  cmd->add_option("--trial", a->trialName, "Trial name in scores.csv (default: the coordinates' file name)");
  cmd->add_option("--moment-coordinates", a->momentCoordinates, "Coordinates whose moments are scored (default: the solver's)");
  cmd->add_option("--contact-reference", a->reference, "In vivo contact force (.sto: F_total, F_medial, F_lateral)")->check(CLI::ExistingFile);
  cmd->add_option("--alignment", a->alignment, "Alignment of the reference: percent or time")->capture_default_str();
  cmd->add_option("--out", a->out, "Result folder (committed as a unit)")->required();
  cmd->add_flag("--overwrite", a->overwrite, "Replace an existing result folder");
  c.run = [a] { return runRunCommand(*a); };
  return c;
}

}  // namespace myoknee::cli
