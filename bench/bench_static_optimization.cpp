// Static optimisation of ps GC5 (Rajagopal-based, 80 muscles) trial ss1, QPs started cold or from
// the previous frame's active set. A run is the whole trial as `myoknee so` does it (inverse
// dynamics, muscle paths, one QP a frame); "frame" is the time per frame and "qp_changes" the
// active-set changes per frame. Skipped when ../shared/data is absent.
#include "myoknee/io/external_loads.h"
#include "myoknee/io/osim.h"
#include "myoknee/io/table.h"
#include "myoknee/solve/static_optimization.h"

#include "bench_data.h"

#include <benchmark/benchmark.h>

#include <filesystem>
#include <memory>
#include <string>

namespace {

std::string data(const std::string& rel) {
  return (myoknee::bench::sharedDataDir() / rel).string();
}

struct PsTrial {
  std::shared_ptr<const myoknee::model::Model> model;
  myoknee::io::Table ik;
  std::unique_ptr<myoknee::mechanics::ExternalLoadSet> loads;
};

/// GC5 with ss1's IK and external loads, loaded once.
const PsTrial* psTrial() {
  static std::unique_ptr<PsTrial> trial;
  if (trial) return trial.get();
  const std::string osim = data("ps/models/GC5.osim");
  if (!std::filesystem::exists(osim)) return nullptr;
  trial = std::make_unique<PsTrial>();
  trial->model = myoknee::model::compile(myoknee::io::readOsim(osim));
  trial->ik = myoknee::io::readSto(data("ps/ik/PS_ngait_og_ss1_kinematics.mot"));
  const auto ext = myoknee::io::readExternalLoads(data("ps/grf/PS_ngait_og_ss1_External_Forces.xml"),
                                                  data("ps/grf/PS_ngait_og_ss1_kinetics.mot"));
  trial->loads = std::make_unique<myoknee::mechanics::ExternalLoadSet>(*trial->model, ext);
  return trial.get();
}

void BM_StaticOptimizationPsSs1(benchmark::State& state) {
  const PsTrial* t = psTrial();
  if (!t) {
    state.SkipWithError("shared data not found: ps/models/GC5.osim");
    return;
  }
  myoknee::solve::StaticOptimizationSettings s;
  s.warmStart = state.range(0) != 0;
  size_t frames = 0;
  long changes = 0;
  for (auto _ : state) {
    const auto r = myoknee::solve::runStaticOptimizationTrial(*t->model, t->ik, t->loads.get(), s);
    frames = r.frames.size();
    changes = 0;
    for (const auto& f : r.frames) changes += f.iterations;
    benchmark::DoNotOptimize(r.activation.data.data());
  }
  state.SetLabel(s.warmStart ? "warm start" : "cold start");
  state.counters["frame"] = benchmark::Counter(static_cast<double>(frames),
                                               benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["qp_changes"] = frames ? static_cast<double>(changes) / static_cast<double>(frames) : 0.0;
}

}  // namespace

BENCHMARK(BM_StaticOptimizationPsSs1)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
