// Speed of the EMG pipeline: 16 raw channels at 2000 Hz for 5 s (band-pass 30–300 Hz order 4,
// notch 50 Hz, rectification, 6 Hz envelope order 4, normalisation, resampling to 100 Hz,
// map to 23 muscles), and the zero-phase band-pass alone on one channel.
#include "myoknee/io/emg_map.h"
#include "myoknee/io/table.h"
#include "myoknee/signal/emg.h"

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>

namespace {

constexpr double kFs = 2000.0;
constexpr int kSamples = 10000;  // 5 s
constexpr int kChannels = 16;

myoknee::io::Table rawEmg() {
  myoknee::io::Table t;
  t.source = "synthetic";
  t.time.resize(kSamples);
  t.data.resize(kSamples, kChannels);
  std::uint64_t s = 12345;
  for (int i = 0; i < kSamples; ++i) {
    t.time[static_cast<size_t>(i)] = i / kFs;
    for (int c = 0; c < kChannels; ++c) {
      s = (1664525u * s + 1013904223u) % 4294967296u;
      const double u = static_cast<double>(s) / 4294967296.0 - 0.5;
      t.data(i, c) = 1e-3 * ((1.0 + std::sin(0.5 * i / kFs * (c + 1))) * u + 0.3 * std::sin(2 * 3.141592653589793 * 50 * i / kFs));
    }
  }
  for (int c = 0; c < kChannels; ++c) t.labels.push_back("ch" + std::to_string(c));
  return t;
}

void BM_EmgPipeline16Channels2000Hz5s(benchmark::State& state) {
  const myoknee::io::Table emg = rawEmg();
  myoknee::io::EmgMap map;
  map.source = "synthetic";
  for (int k = 0; k < 23; ++k) map.entries.push_back({"ch" + std::to_string(k % kChannels), "m" + std::to_string(k), k + 2});
  std::vector<double> times;
  for (double t = 0.0; t <= emg.time.back(); t += 0.01) times.push_back(t);
  const myoknee::signal::EmgSettings s;
  for (auto _ : state) benchmark::DoNotOptimize(myoknee::signal::calcExcitations(emg, {}, map, {}, &times, s));
  state.SetItemsProcessed(state.iterations() * kSamples * kChannels);
}

void BM_ZeroPhaseBandpassOneChannel(benchmark::State& state) {
  const myoknee::io::Table emg = rawEmg();
  const myoknee::signal::ZeroPhaseFilter f(
      myoknee::signal::designButterworth(4, myoknee::signal::BandType::Bandpass, 30.0, 300.0, kFs));
  std::vector<double> y(kSamples), work(kSamples + 2 * f.padLength());
  for (auto _ : state) {
    f.apply(emg.data.col(0).data(), kSamples, y.data(), work);
    benchmark::DoNotOptimize(y.data());
  }
  state.SetItemsProcessed(state.iterations() * kSamples);
}

}  // namespace

BENCHMARK(BM_EmgPipeline16Channels2000Hz5s)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ZeroPhaseBandpassOneChannel)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
