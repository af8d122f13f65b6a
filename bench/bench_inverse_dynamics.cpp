// Inverse dynamics per frame on the real models (skipped when ../shared/data is absent).
#include "myoknee/io/external_loads.h"
#include "myoknee/io/osim.h"
#include "myoknee/io/table.h"
#include "myoknee/mechanics/external_loads.h"
#include "myoknee/mechanics/inverse_dynamics.h"
#include "myoknee/mechanics/inverse_dynamics_trial.h"
#include "myoknee/mechanics/kinematics.h"

#include "allocation_counter.h"

#include "bench_data.h"

#include <benchmark/benchmark.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include <filesystem>
#include <memory>



namespace {

std::string data(const std::string& rel) {
  return (myoknee::bench::sharedDataDir() / rel).string();
}

using namespace myoknee;

/// The jam-walking trial: lenhart2015, its COMAK coordinates and its ground reaction forces.
struct JamWalking {
  std::unique_ptr<const model::Model> model;
  io::Table q;
  std::unique_ptr<mechanics::ExternalLoadSet> loads;
};

/// Loads the trial, or marks the benchmark skipped and returns false when the data is absent.
bool loadJamWalking(benchmark::State& state, JamWalking& j) {
  const std::string osim = data("jam-walking/model/lenhart2015.osim");
  if (!std::filesystem::exists(osim)) {
    state.SkipWithError("shared data not found");
    return false;
  }
  j.model = model::compile(io::readOsim(osim), model::CompileOptions::withoutContact());
  j.q = io::readSto(data("jam-walking/reference/results/comak/walking_values.sto"));
  j.loads = std::make_unique<mechanics::ExternalLoadSet>(
      *j.model, io::readExternalLoads(data("jam-walking/motion/overground_17_ext_loads.xml")));
  return true;
}

/// Times one frame (row `row` of Q at time t, with fixed speeds and accelerations): kinematics, the
/// ground reactions, inverse dynamics; counts the allocations inside the timed loop.
void timeOneFrame(benchmark::State& state, const model::Model& model, const Eigen::MatrixXd& Q, const mechanics::ExternalLoadSet& loads,
                  Eigen::Index row, double t, const mechanics::InverseDynamicsOptions& options) {
  model::Data d(model);
  std::vector<mechanics::BodyLoad> bodyLoads;
  long allocsInLoop = 0;
  for (auto _ : state) {
    const long a0 = allocationCount.load();
    d.q = Q.row(row).transpose();
    d.qdot.setConstant(0.1);
    d.qddot.setConstant(0.2);
    mechanics::calcPositionKinematics(model, d);
    bodyLoads.clear();
    loads.calcLoads(model, d, t, bodyLoads);
    mechanics::calcInverseDynamics(model, d, bodyLoads, options);
    benchmark::DoNotOptimize(d.tau.data());
    allocsInLoop += allocationCount.load() - a0;
  }
  state.counters["allocs/frame"] = static_cast<double>(allocsInLoop) / static_cast<double>(state.iterations());
}

/// One frame of lenhart2015 walking: kinematics, GRF, ligaments, inverse dynamics.
void BM_InverseDynamicsFrameLenhart2015(benchmark::State& state) {
  JamWalking j;
  if (!loadJamWalking(state, j)) return;
  const auto& model = j.model;
  const io::Table& q = j.q;
  const mechanics::ExternalLoadSet& loads = *j.loads;
  const Eigen::MatrixXd Q = mechanics::coordinatesFromTable(*model, q);
  mechanics::InverseDynamicsOptions options;
  options.ligaments = state.range(0) != 0;
  const Eigen::Index row = 30;
  timeOneFrame(state, *model, Q, loads, row, q.time[row], options);
  state.SetLabel(options.ligaments ? "with 76 ligaments" : "without ligaments");
}

/// The whole jam-walking trial through runInverseDynamicsTrial (filter, splines, 107 frames).
void BM_InverseDynamicsTrialJamWalking(benchmark::State& state) {
  JamWalking j;
  if (!loadJamWalking(state, j)) return;
  const auto& model = j.model;
  const io::Table& q = j.q;
  const mechanics::ExternalLoadSet& loads = *j.loads;
  mechanics::TrialSettings s;
  s.lowpassCutoff = 6;
  s.startTime = 1.26;
  s.endTime = 2.32;
  for (auto _ : state) benchmark::DoNotOptimize(mechanics::runInverseDynamicsTrial(*model, q, &loads, s));
}

/// One frame of dm-bouncy on P1_lenhart2015 (the model and trial of bench_comak): kinematics, GRF,
/// ligaments, inverse dynamics; the reference scripts/bench divides a COMAK frame by.
void BM_InverseDynamicsFrameP1Lenhart2015DmBouncy(benchmark::State& state) {
  const std::string osim = data("dm-bouncy/model/P1_lenhart2015.osim");
  if (!std::filesystem::exists(osim)) {
    state.SkipWithError("shared data not found");
    return;
  }
  const auto model = model::compile(io::readOsim(osim), model::CompileOptions::withoutContact());
  const io::Table q = io::readSto(data("dm-bouncy/trial/DM_bouncy1_1_IK.mot"));
  const mechanics::ExternalLoadSet loads(*model, io::readExternalLoads(data("dm-bouncy/trial/DM_bouncy1_1_grf_Setup.xml")));
  const Eigen::MatrixXd Q = mechanics::coordinatesFromTable(*model, q);
  const Eigen::Index row = Q.rows() / 2;
  timeOneFrame(state, *model, Q, loads, row, q.time[static_cast<size_t>(row)], {});
}

}  // namespace

BENCHMARK(BM_InverseDynamicsFrameP1Lenhart2015DmBouncy)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_InverseDynamicsFrameLenhart2015)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_InverseDynamicsTrialJamWalking)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
