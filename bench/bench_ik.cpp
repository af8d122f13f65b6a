// Inverse kinematics time per frame on lenhart2015 / overground_17, and heap allocations per frame
// (skipped when ../shared/data is absent).
#include "myoknee/io/ik_settings.h"
#include "myoknee/io/osim.h"
#include "myoknee/io/trc.h"
#include "myoknee/mechanics/inverse_kinematics.h"

#include "allocation_counter.h"

#include "bench_data.h"

#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>

namespace {

std::string data(const std::string& rel) {
  return (myoknee::bench::sharedDataDir() / rel).string();
}

void BM_IkFrameLenhart2015(benchmark::State& state) {
  const std::string osim = data("jam-walking/model/lenhart2015.osim");
  if (!std::filesystem::exists(osim)) {
    state.SkipWithError(("shared data not found: " + osim).c_str());
    return;
  }
  using namespace myoknee;
  model::ModelSpec spec = io::readOsim(osim);
  io::readMarkerSet(data("jam-walking/model/lenhart2015_markers.xml"), spec);
  auto model = model::compile(spec, model::CompileOptions::withoutContact());
  const auto settings = io::readIKSettings(data("jam-walking/reference/inputs/comak_inverse_kinematics_settings.xml"));
  const io::MarkerTable markers = io::readTrc(data("jam-walking/motion/overground_17.trc"));
  const auto problem = mechanics::makeIKProblem(*model, markers, &settings.tasks);
  model::Data d(*model);
  mechanics::IKWorkspace ws(*model, problem);
  // Warm start as in a trial: solve the first frame once, then step through the frames.
  mechanics::IKProblem first = problem;
  first.maxIterations = 2000;
  mechanics::solveIKFrame(*model, d, first, ws, markers, 0);
  Eigen::Index f = 1;
  int iterations = 0;
  long allocs = 0;
  for (auto _ : state) {
    const long a0 = allocationCount.load();
    const auto st = mechanics::solveIKFrame(*model, d, problem, ws, markers, f);
    allocs += allocationCount.load() - a0;
    iterations += st.iterations;
    benchmark::DoNotOptimize(st.cost);
    if (++f >= 473) f = 1;
  }
  state.counters["iterations/frame"] = benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
  state.counters["allocs/frame"] = benchmark::Counter(static_cast<double>(allocs), benchmark::Counter::kAvgIterations);
}

}  // namespace

BENCHMARK(BM_IkFrameLenhart2015)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
