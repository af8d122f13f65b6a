// The SciPy reference values of tests/fixtures/emg_reference.py and the synthetic EMG-like
// signal it was computed on, generated here the same way.
#pragma once

#include "myoknee/signal/butterworth.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace myoknee::test {

/// One record of emg_reference.txt: the words before the first '|' and the number groups after.
struct ReferenceRecord {
  std::vector<std::string> key;
  std::vector<std::vector<double>> groups;
};

inline std::vector<ReferenceRecord> readEmgReference() {
  std::ifstream in(std::string(MYOKNEE_SOURCE_DIR) + "/tests/fixtures/emg_reference.txt");
  EXPECT_TRUE(in) << "tests/fixtures/emg_reference.txt missing: run tests/fixtures/emg_reference.py";
  std::vector<ReferenceRecord> out;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    ReferenceRecord r;
    std::string w;
    while (ss >> w && w != "|") r.key.push_back(w);
    r.groups.emplace_back();
    while (ss >> w) {
      if (w == "|") r.groups.emplace_back();
      else r.groups.back().push_back(std::stod(w));
    }
    out.push_back(std::move(r));
  }
  return out;
}

/// The record whose key starts with `a b` (e.g. "emg", "envelope"); fails the test if absent.
inline const ReferenceRecord& findRecord(const std::vector<ReferenceRecord>& all, const std::string& a, const std::string& b) {
  for (const auto& r : all)
    if (r.key.size() >= 2 && r.key[0] == a && r.key[1] == b) return r;
  ADD_FAILURE() << "no record '" << a << " " << b << "' in emg_reference.txt";
  static const ReferenceRecord empty;
  return empty;
}

constexpr double kReferenceRate = 2000.0;
constexpr int kReferenceSamples = 4000;

/// The synthetic EMG-like signal of emg_reference.py (volts, 2000 Hz, 2 s).
inline std::vector<double> emgLikeSignal() {
  const double pi = 3.14159265358979323846;
  std::vector<double> x(kReferenceSamples);
  std::uint64_t s = 12345;
  for (int i = 0; i < kReferenceSamples; ++i) {
    s = (1664525u * s + 1013904223u) % 4294967296u;
    const double u = static_cast<double>(s) / 4294967296.0 - 0.5;
    const double t = i / kReferenceRate;
    const double burst = 0.2 + std::exp(-std::pow((t - 0.7) / 0.15, 2)) + 0.6 * std::exp(-std::pow((t - 1.4) / 0.1, 2));
    x[i] = 1e-3 * (burst * u + 0.3 * std::sin(2 * pi * 50 * t) + 0.05 * std::sin(2 * pi * 13 * t + 0.3) + 0.2);
  }
  return x;
}

/// The filter band named as emg_reference.py names it ("lowpass", "highpass", "bandpass", "bandstop").
inline myoknee::signal::BandType bandType(const std::string& s) {
  using myoknee::signal::BandType;
  if (s == "lowpass") return BandType::Lowpass;
  if (s == "highpass") return BandType::Highpass;
  if (s == "bandpass") return BandType::Bandpass;
  return BandType::Bandstop;
}

}  // namespace myoknee::test
