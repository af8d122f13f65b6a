// Inverse dynamics per frame on the real models (skipped when ../shared/data is absent).
#include "myoknee/io/external_loads.h"
#include "myoknee/io/osim.h"
#include "myoknee/io/table.h"
#include "myoknee/mechanics/external_loads.h"
#include "myoknee/mechanics/inverse_dynamics.h"
#include "myoknee/mechanics/inverse_dynamics_trial.h"
#include "myoknee/mechanics/kinematics.h"

#include "allocation_counter.h"

#include <benchmark/benchmark.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include <filesystem>
#include <memory>



namespace {

std::string data(const std::string& rel) {
  return (std::filesystem::path(MYOKNEE_SOURCE_DIR) / ".." / "shared" / "data" / rel).string();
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

/// One frame of lenhart2015 walking: kinematics, GRF, ligaments, inverse dynamics.
void BM_InverseDynamicsFrameLenhart2015(benchmark::State& state) {
  long allocsInLoop = 0;
  JamWalking j;
  if (!loadJamWalking(state, j)) return;
  const auto& model = j.model;
  const io::Table& q = j.q;
  const mechanics::ExternalLoadSet& loads = *j.loads;
  const Eigen::MatrixXd Q = mechanics::coordinatesFromTable(*model, q);
  model::Data d(*model);
  mechanics::InverseDynamicsOptions options;
  options.ligaments = state.range(0) != 0;
  std::vector<mechanics::BodyLoad> bodyLoads;
  const Eigen::Index row = 30;
  const double t = q.time[row];
  for (auto _ : state) {
    const long a0 = allocationCount.load();
    d.q = Q.row(row).transpose();
    d.qdot.setConstant(0.1);
    d.qddot.setConstant(0.2);
    mechanics::calcPositionKinematics(*model, d);
    loads.calcLoads(*model, d, t, bodyLoads);
    mechanics::calcInverseDynamics(*model, d, bodyLoads, options);
    benchmark::DoNotOptimize(d.tau.data());
    allocsInLoop += allocationCount.load() - a0;
  }
  state.counters["allocs/frame"] = static_cast<double>(allocsInLoop) / static_cast<double>(state.iterations());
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

}  // namespace

BENCHMARK(BM_InverseDynamicsFrameLenhart2015)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_InverseDynamicsTrialJamWalking)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
