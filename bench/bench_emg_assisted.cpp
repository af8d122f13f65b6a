// EMG-assisted neural solution on the Rajagopal GC5 model (ps ss1, left-leg hip/knee/ankle
// flexion, EMG from the c3d): one frame's gradient solve, and the whole trial per frame
// (inverse dynamics, paths, EMG delay and every frame). And CEINMS's execution from CEINMS's own
// files (ceinms/reference-calibration, Running1, 78 frames, 34 MTUs, 4 DoFs), per frame beside
// CEINMS's own times (issue 12 item 5): hybrid (synthMTUs iliacus and psoas only), EMG-assisted
// with the stiff and with the equilibrium-elastic tendon, uncalibrated and calibrated subject.
// Skipped when ../shared/data is absent.
#include "myoknee/io/c3d.h"
#include "myoknee/io/ceinms.h"
#include "myoknee/io/ceinms_calibration.h"
#include "myoknee/solve/ceinms_execution.h"
#include "myoknee/io/c3d_export.h"
#include "myoknee/io/emg_map.h"
#include "myoknee/io/external_loads.h"
#include "myoknee/io/osim.h"
#include "myoknee/io/table.h"
#include "myoknee/signal/emg.h"
#include "myoknee/solve/emg_assisted.h"

#include "bench_data.h"

#include <benchmark/benchmark.h>

#include <filesystem>
#include <memory>
#include <optional>

namespace {

using namespace myoknee;

std::string data(const std::string& rel) {
  return (myoknee::bench::sharedDataDir() / rel).string();
}

struct PsTrial {
  std::unique_ptr<const model::Model> model;
  io::Table ik, excitations;
  std::unique_ptr<mechanics::ExternalLoadSet> loads;
  solve::EmgAssistedSettings settings;
};

bool loadPs(benchmark::State& state, PsTrial& p) {
  if (!std::filesystem::exists(data("ps/c3d/PS_ngait_og_ss1.c3d"))) {
    state.SkipWithError("shared data not found");
    return false;
  }
  p.model = model::compile(io::readOsim(data("ps/models/GC5.osim")));
  p.ik = io::readSto(data("ps/ik/PS_ngait_og_ss1_kinematics.mot"));
  p.loads = std::make_unique<mechanics::ExternalLoadSet>(
      *p.model, io::readExternalLoads(data("ps/grf/PS_ngait_og_ss1_External_Forces.xml"), data("ps/grf/PS_ngait_og_ss1_kinetics.mot")));
  const io::EmgMap map = io::readEmgMap(std::string(MYOKNEE_SOURCE_DIR) + "/tests/fixtures/ps_emg_map.csv");
  const io::C3dFile c3d = io::readC3d(data("ps/c3d/PS_ngait_og_ss1.c3d"));
  io::Table raw = io::c3dAnalogTable(c3d, map.channels());
  for (double& t : raw.time) t -= (618 - c3d.firstFrame) / c3d.frameRate;  // t = 0 at the first TRC frame
  p.excitations = signal::calcExcitations(raw, {}, map, {}, nullptr, signal::EmgSettings{}).excitations;
  p.settings.coordinates = {"hip_flexion_l", "knee_angle_l", "ankle_angle_l"};
  p.settings.trial.startTime = p.ik.time.front();
  p.settings.trial.endTime = p.ik.time.back();
  return true;
}

void BM_EmgAssistedTrialPerFrameGc5(benchmark::State& state) {
  PsTrial p;
  if (!loadPs(state, p)) return;
  size_t frames = 0;
  for (auto _ : state) {
    const auto r = solve::runEmgAssistedTrial(*p.model, p.ik, p.loads.get(), p.excitations, p.settings);
    frames = r.frames.size();
    benchmark::DoNotOptimize(r.force.data.sum());
  }
  state.counters["frames"] = static_cast<double>(frames);
  state.counters["per_frame"] = benchmark::Counter(static_cast<double>(frames) * static_cast<double>(state.iterations()),
                                                   benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_EmgAssistedFrameSolveGc5(benchmark::State& state) {
  PsTrial p;
  if (!loadPs(state, p)) return;
  // Capture frame 60 (mid stance) with its history, and the previous frame's solution as start.
  std::optional<solve::EmgAssistedFrameInput> frame;
  Eigen::VectorXd start;
  solve::EmgAssistedResult r = solve::runEmgAssistedTrial(
      *p.model, p.ik, p.loads.get(), p.excitations, p.settings,
      [&](int f, const solve::EmgAssistedFrameInput& in, const solve::EmgAssistedFrameSolver&, const Eigen::VectorXd& e,
          const solve::EmgAssistedFrameReport&) {
        if (f == 59) start = e;
        if (f == 60) frame.emplace(in);
      });
  const auto muscles = solve::makeEmgAssistedMuscles(*p.model, r.muscles, p.settings);
  const muscle::CeinmsCurves curves = muscle::CeinmsCurves::defaults();
  int nFree = 0, nTracked = 0;
  for (size_t j = 0; j < muscles.size(); ++j) nFree += frame->free[j], nTracked += frame->tracked[j];
  solve::EmgAssistedFrameSolver solver(curves, muscles, static_cast<int>(frame->tauId.size()), nFree, nTracked);
  Eigen::VectorXd e = start;
  int iterations = 0;
  for (auto _ : state) {
    e = start;
    for (Eigen::Index j = 0; j < e.size(); ++j)
      if (!std::isnan(frame->emg[j])) e[j] = frame->emg[j];
    iterations = solver.solve(*frame, p.settings.weights, p.settings.solver, e).iterations;
    benchmark::DoNotOptimize(e.data());
  }
  state.counters["muscles"] = static_cast<double>(muscles.size());
  state.counters["iterations"] = iterations;
}

/// args: subject (0 uncal, 1 cal), mode (0 hybrid, 1 EMG-assisted stiff, 2 EMG-assisted elastic).
void BM_CeinmsExecutionRunning1PerFrame(benchmark::State& state) {
  const std::string ref = data("ceinms/reference-calibration/");
  if (!std::filesystem::exists(ref + "setup_uncal__Running1__EA.xml")) {
    state.SkipWithError("shared data not found");
    return;
  }
  const auto setup = io::readCeinmsExecutionSetup(ref + (state.range(0) ? "setup_cal__Running1__EA.xml" : "setup_uncal__Running1__EA.xml"));
  const io::CeinmsSubject subject = io::readCeinmsSubject(setup.subjectFile);
  const io::CeinmsExcitationMap map = io::readCeinmsExcitationMap(setup.excitationGeneratorFile);
  const io::CeinmsInputData input = io::readCeinmsInputData(setup.inputDataFile);
  io::CeinmsExecution e = io::readCeinmsExecution(setup.executionFile);
  if (state.range(1) == 0) {  // CEINMS's hybrid: the MTUs with EMG fixed to it
    e.adjustMtus.clear();
    e.gamma = 0;
  }
  if (state.range(1) == 2) e.tendon = io::CeinmsExecution::Tendon::equilibriumElastic;
  size_t frames = 0;
  double iterations = 0;
  int unconverged = 0;
  for (auto _ : state) {
    const solve::CeinmsExecutionResult r = solve::runCeinmsExecution(subject, map, e, input, "Running1");
    frames = r.run.frames.size();
    iterations = 0;
    for (const auto& f : r.run.frames) iterations += f.report.iterations;
    unconverged = r.run.unconverged();
    benchmark::DoNotOptimize(r.run.force.data.sum());
  }
  state.counters["frames"] = static_cast<double>(frames);
  state.counters["iterations/frame"] = iterations / static_cast<double>(frames);
  state.counters["unconverged"] = unconverged;
  state.counters["per_frame"] = benchmark::Counter(static_cast<double>(frames) * static_cast<double>(state.iterations()),
                                                   benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

}  // namespace

BENCHMARK(BM_CeinmsExecutionRunning1PerFrame)
    ->ArgsProduct({{0, 1}, {0, 1, 2}})
    ->ArgNames({"calibrated", "mode"})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();
BENCHMARK(BM_EmgAssistedFrameSolveGc5)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_EmgAssistedTrialPerFrameGc5)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK_MAIN();
