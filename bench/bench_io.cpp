// Reading speed of the file formats on the real data (skipped when ../shared/data is absent).
#include "myoknee/io/mesh.h"
#include "myoknee/io/osim.h"
#include "myoknee/io/table.h"

#include "bench_data.h"

#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>

namespace {

std::string data(const std::string& rel) {
  return (myoknee::bench::sharedDataDir() / rel).string();
}

template <class F>
void runIfPresent(benchmark::State& state, const std::string& path, F f) {
  if (!std::filesystem::exists(path)) {
    state.SkipWithError(("shared data not found: " + path).c_str());
    return;
  }
  for (auto _ : state) benchmark::DoNotOptimize(f(path));
}

void BM_ReadBinaryStl52k(benchmark::State& s) {
  runIfPresent(s, data("dm/Geometry/Tibial Insert decimated.stl"), [](const std::string& p) { return myoknee::io::readMesh(p); });
}
void BM_ReadGrfSto3809Rows(benchmark::State& s) {
  runIfPresent(s, data("dm/trials/DM_ngait_og1_grf.sto"), [](const std::string& p) { return myoknee::io::readSto(p); });
}
void BM_ReadOsimDM(benchmark::State& s) {
  runIfPresent(s, data("dm/DM.osim"), [](const std::string& p) { return myoknee::io::readOsim(p); });
}

}  // namespace

BENCHMARK(BM_ReadBinaryStl52k)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadGrfSto3809Rows)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadOsimDM)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
