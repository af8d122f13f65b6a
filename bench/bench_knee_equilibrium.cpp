// One quasi-static knee equilibrium solve on DM (11 secondary coordinates, both contact pairs,
// 149 ligaments, 44 muscles at activation 0.01 with passive force) at 30° of knee flexion:
// cold (from the model's default secondary coordinates, contact caches empty) and warm-started
// (from the equilibrium at 25°, as passive flexion steps). Skipped without ../shared/data.
#include "myoknee/io/osim.h"
#include "myoknee/mechanics/knee_equilibrium.h"
#include "myoknee/units.h"

#include "allocation_counter.h"

#include "bench_data.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <new>



namespace {

using namespace myoknee;

struct DM {
  std::unique_ptr<const model::Model> model;
  std::unique_ptr<model::Data> data;
  std::unique_ptr<mechanics::EquilibriumWorkspace> ws;
  mechanics::EquilibriumOptions options;
  mechanics::EquilibriumLoads loads;
  Eigen::VectorXd qDefault, qWarm;
  int flex = 0;
};

DM* loadDM() {
  static DM dm;
  static bool tried = false;
  if (tried) return dm.model ? &dm : nullptr;
  tried = true;
  const std::string osim = (myoknee::bench::sharedDataDir() / "dm/DM.osim").string();
  if (!std::filesystem::exists(osim)) return nullptr;
  dm.model = model::compile(io::readOsim(osim));
  dm.data = std::make_unique<model::Data>(*dm.model);
  dm.ws = std::make_unique<mechanics::EquilibriumWorkspace>(*dm.model, dm.options);
  dm.loads.defaultActivation = 0.01;
  dm.flex = dm.model->requireCoordinate("knee_flex_r", "bench").value;
  dm.qDefault = dm.data->q;
  dm.data->q[dm.flex] = 25 * kDegToRad;
  mechanics::solveKneeEquilibrium(*dm.model, *dm.data, dm.loads, dm.options, *dm.ws);
  dm.qWarm = dm.data->q;
  return &dm;
}

void run(benchmark::State& state, bool warm) {
  DM* dm = loadDM();
  if (!dm) {
    state.SkipWithError("shared data not found");
    return;
  }
  int iterations = 0, failed = 0;
  long allocs = 0;
  for (auto _ : state) {
    state.PauseTiming();
    dm->data->q = warm ? dm->qWarm : dm->qDefault;
    dm->data->q[dm->flex] = 30 * kDegToRad;
    if (!warm)
      for (auto& c : dm->data->contacts) std::fill(c.hitTriangle.begin(), c.hitTriangle.end(), -1);
    state.ResumeTiming();
    const long a0 = allocationCount.load();
    const auto rep = mechanics::solveKneeEquilibrium(*dm->model, *dm->data, dm->loads, dm->options, *dm->ws);
    allocs += allocationCount.load() - a0;
    iterations += rep.newtonIterations;
    failed += rep.converged() ? 0 : 1;
  }
  state.counters["newton_iterations"] = benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
  state.counters["failed"] = failed;
  state.counters["allocs/iteration"] = iterations ? static_cast<double>(allocs) / iterations : 0.0;
}

void BM_KneeEquilibriumDMCold(benchmark::State& state) { run(state, false); }
void BM_KneeEquilibriumDMWarm(benchmark::State& state) { run(state, true); }
BENCHMARK(BM_KneeEquilibriumDMCold)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_KneeEquilibriumDMWarm)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
