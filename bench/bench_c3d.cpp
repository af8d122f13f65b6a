// Reading speed of a ps C3D trial (145 frames, 51 markers, 36 analog channels at 1200 Hz) and of
// its force-plate loads (skipped when ../shared/data is absent).
#include "myoknee/io/c3d.h"
#include "myoknee/io/c3d_force_plates.h"

#include "bench_data.h"

#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>

namespace {

std::string psC3d() {
  return (myoknee::bench::sharedDataDir() / "ps" / "c3d" / "PS_ngait_og_ss1.c3d").string();
}

void BM_ReadC3dPsSs1(benchmark::State& state) {
  const std::string path = psC3d();
  if (!std::filesystem::exists(path)) {
    state.SkipWithError(("shared data not found: " + path).c_str());
    return;
  }
  for (auto _ : state) benchmark::DoNotOptimize(myoknee::io::readC3d(path));
}

void BM_ForcePlateLoadsPsSs1(benchmark::State& state) {
  const std::string path = psC3d();
  if (!std::filesystem::exists(path)) {
    state.SkipWithError(("shared data not found: " + path).c_str());
    return;
  }
  const auto file = myoknee::io::readC3d(path);
  for (auto _ : state) benchmark::DoNotOptimize(myoknee::io::calcForcePlateLoads(file));
}

}  // namespace

BENCHMARK(BM_ReadC3dPsSs1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ForcePlateLoadsPsSs1)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
