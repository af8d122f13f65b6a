// Time to scale Rajagopal2015 with OpenSim's ScaleTool setup (ps/models; skipped when
// ../shared/data is absent): the whole run (scale factors, scaled spec, two compiles, muscle
// lengths, static-pose IK and marker placement) from the read spec and marker table.
#include "myoknee/io/osim.h"
#include "myoknee/io/scale_settings.h"
#include "myoknee/io/trc.h"
#include "myoknee/mechanics/scale.h"

#include "bench_data.h"

#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>

namespace {

std::string data(const std::string& rel) {
  return (myoknee::bench::sharedDataDir() / rel).string();
}

void BM_ScaleToolRajagopal2015(benchmark::State& state) {
  const std::string osim = data("ps/models/Rajagopal2015_no_arms.osim");
  if (!std::filesystem::exists(osim)) {
    state.SkipWithError(("shared data not found: " + osim).c_str());
    return;
  }
  using namespace myoknee;
  const model::ModelSpec generic = io::readOsim(osim);
  const io::ScaleSettings settings = io::readScaleSettings(data("ps/models/scale-opensim45/setup_scale.xml"));
  const io::MarkerTable markers = io::readTrc(settings.scalerMarkerPath);
  for (auto _ : state) {
    const mechanics::ScaleResult r = mechanics::runScaleTool(generic, settings, &markers, &markers);
    benchmark::DoNotOptimize(r.scaledMass);
  }
}

}  // namespace

BENCHMARK(BM_ScaleToolRajagopal2015)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
