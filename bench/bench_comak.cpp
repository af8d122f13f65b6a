// COMAK over the dm-bouncy trial (P1_lenhart2015, DM_bouncy1, 0–0.8 s every 0.01 s: 81 frames;
// the seed authors' settings), plain, EMG-assisted and plain with activation dynamics: time per frame (the whole trial, settle
// included, divided by the frames), iterations per frame, full evaluations (contact with its
// stiffness, ligaments, muscles, inverse dynamics) per iteration, heap allocations per frame (the
// whole run, setup and result tables included, divided by the frames; and the frame loop alone).
// The seed authors' implementation takes 8.5 s a frame plain and 6.6 s EMG-assisted on this kind
// of machine. The reference: one inverse-dynamics frame of the same model and frames (no contact).
// Skipped without the shared data ($MYOKNEE_DATA, else ../shared/data).
#include "myoknee/io/emg_map.h"
#include "myoknee/io/external_loads.h"
#include "myoknee/io/osim.h"
#include "myoknee/io/table.h"
#include "myoknee/mechanics/inverse_dynamics.h"
#include "myoknee/mechanics/kinematics.h"
#include "myoknee/mechanics/trial.h"
#include "myoknee/solve/comak.h"

#include "allocation_counter.h"

#include "bench_data.h"

#include <benchmark/benchmark.h>

#include <filesystem>

namespace {

using namespace myoknee;

std::string data(const std::string& relative) {
  return (myoknee::bench::sharedDataDir() / relative).lexically_normal().string();
}

struct Setup {
  std::unique_ptr<const model::Model> model;
  std::unique_ptr<mechanics::ExternalLoadSet> loads;
  mechanics::Trial plain, emg;
};

Setup* load() {
  static Setup s;
  static bool tried = false;
  if (tried) return s.model ? &s : nullptr;
  tried = true;
  if (!std::filesystem::exists(data("dm-bouncy/model/P1_lenhart2015.osim"))) return nullptr;
  model::ModelSpec spec = io::readOsim(data("dm-bouncy/model/P1_lenhart2015.osim"));
  io::readActuatorForceSet(data("dm-bouncy/model/lenhart2015_reserve_actuators.xml"), spec);
  s.model = model::compile(spec);
  const io::Table ik = io::readSto(data("dm-bouncy/trial/DM_bouncy1_1_IK.mot"));
  s.loads = std::make_unique<mechanics::ExternalLoadSet>(*s.model, io::readExternalLoads(data("dm-bouncy/trial/DM_bouncy1_1_grf_Setup.xml")));
  const io::Table envelopes = io::readSto(data("dm-bouncy/trial/DM_bouncy1_1_emg.sto"));
  const io::EmgMap map = io::readEmgMap(data("dm-bouncy/trial/emg_to_muscle_map.csv"));
  io::Table emg;
  emg.time = envelopes.time;
  emg.data.resize(envelopes.rows(), static_cast<Eigen::Index>(map.entries.size()));
  for (size_t i = 0; i < map.entries.size(); ++i) {
    emg.labels.push_back(map.entries[i].muscle);
    emg.data.col(static_cast<Eigen::Index>(i)) = envelopes.data.col(envelopes.requireColumn(map.entries[i].channel));
  }
  mechanics::TrialSettings ts;
  for (int i = 0; i <= 80; ++i) ts.times.push_back(0.01 * i);
  ts.inverseDynamics = ts.musclePaths = false;
  ts.electromechanicalDelay = 0;
  s.plain = mechanics::prepareTrial(*s.model, ik, s.loads.get(), nullptr, ts);
  s.emg = mechanics::prepareTrial(*s.model, ik, s.loads.get(), &emg, ts);
  return &s;
}

void run(benchmark::State& state, bool emgAssisted, bool activationDynamics = false) {
  Setup* s = load();
  if (!s) {
    state.SkipWithError("shared data not found");
    return;
  }
  solve::ComakSettings settings;
  settings.muscleForce = solve::ComakMuscleForce::RigidTendon;
  settings.contactEnergyWeight = 1;
  if (emgAssisted) settings.emgWeight = 1;
  settings.activationDynamics.enabled = activationDynamics;
  const mechanics::Trial& trial = emgAssisted ? s->emg : s->plain;
  long allocs = 0, frames = 0, iterations = 0, evaluations = 0, unconverged = 0;
  // The frame loop alone: allocations between the progress calls of consecutive frames.
  long loopAllocs = 0, loopFrames = 0, atLastFrame = 0;
  const solve::ComakProgress progress = [&](const solve::ComakFrameReport&, int frame, int) {
    const long now = allocationCount.load();
    if (frame > 0) loopAllocs += now - atLastFrame, ++loopFrames;
    atLastFrame = now;
  };
  for (auto _ : state) {
    const long a0 = allocationCount.load();
    const solve::ComakResult r = solve::solveComak(*s->model, trial, settings, progress);
    allocs += allocationCount.load() - a0;
    frames += static_cast<long>(r.frames.size());
    for (const auto& f : r.frames) iterations += f.iterations, evaluations += f.residualEvaluations;
    unconverged += r.unconverged();
  }
  state.counters["frames"] = benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kAvgIterations);
  state.counters["s_per_frame"] = benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["iterations/frame"] = static_cast<double>(iterations) / static_cast<double>(frames);
  state.counters["evaluations/iteration"] = static_cast<double>(evaluations) / static_cast<double>(iterations);
  state.counters["allocs/frame"] = static_cast<double>(allocs) / static_cast<double>(frames);
  state.counters["loop_allocs/frame"] = loopFrames ? static_cast<double>(loopAllocs) / static_cast<double>(loopFrames) : 0.0;
  state.counters["unconverged"] = static_cast<double>(unconverged);
}

/// The reference timed in the same run (absolute times move with the machine's load; the ratio of a
/// COMAK frame to it moves less): one inverse-dynamics frame of the same model and trial (kinematics,
/// GRF, gravity, springs, ligaments; no contact, no muscles), averaged over the 81 frames.
void BM_InverseDynamicsFrameDmBouncy(benchmark::State& state) {
  Setup* s = load();
  if (!s) {
    state.SkipWithError("shared data not found");
    return;
  }
  model::Data d(*s->model);
  mechanics::InverseDynamicsOptions options;
  options.contacts = false;
  std::vector<mechanics::BodyLoad> bodyLoads;
  bodyLoads.reserve(8);
  const mechanics::Trial& trial = s->plain;
  long frames = 0, allocs = 0;
  for (auto _ : state) {
    const long a0 = allocationCount.load();
    for (Eigen::Index f = 0; f < trial.q.rows(); ++f, ++frames) {
      d.q = trial.q.row(f).transpose();
      d.qdot = trial.qdot.row(f).transpose();
      d.qddot = trial.qddot.row(f).transpose();
      mechanics::calcPositionKinematics(*s->model, d);
      bodyLoads.clear();
      s->loads->calcLoads(*s->model, d, trial.time[static_cast<size_t>(f)], bodyLoads);
      mechanics::calcInverseDynamics(*s->model, d, bodyLoads, options);
      benchmark::DoNotOptimize(d.tau.data());
    }
    allocs += allocationCount.load() - a0;
  }
  state.counters["s_per_frame"] = benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["allocs/frame"] = static_cast<double>(allocs) / static_cast<double>(frames);
}

void BM_ComakDmBouncy(benchmark::State& state) { run(state, false); }
void BM_ComakDmBouncyEmgAssisted(benchmark::State& state) { run(state, true); }
void BM_ComakDmBouncyActivationDynamics(benchmark::State& state) { run(state, false, true); }

}  // namespace

BENCHMARK(BM_InverseDynamicsFrameDmBouncy)->Unit(benchmark::kMillisecond)->Iterations(200)->MeasureProcessCPUTime();
BENCHMARK(BM_ComakDmBouncy)->Unit(benchmark::kMillisecond)->Iterations(2)->MeasureProcessCPUTime();
BENCHMARK(BM_ComakDmBouncyEmgAssisted)->Unit(benchmark::kMillisecond)->Iterations(2)->MeasureProcessCPUTime();
BENCHMARK(BM_ComakDmBouncyActivationDynamics)->Unit(benchmark::kMillisecond)->Iterations(2)->MeasureProcessCPUTime();

BENCHMARK_MAIN();
