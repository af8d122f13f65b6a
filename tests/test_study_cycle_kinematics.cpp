// study/cycle_kinematics: the normalisation to 0–100 % of each cycle, the mean and SD over cycles
// on a synthetic series with a known answer, the table's units, and the reference reader.
#include "myoknee/error.h"
#include "myoknee/io/table.h"
#include "myoknee/study/cycle_kinematics.h"
#include "myoknee/units.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

using namespace myoknee;

namespace {

/// Six series over 0–2.5 s (0.01 s rows), linear in time within each of the cycles 0–1 s and
/// 1–2.5 s: cycle 1 = 1 + 2·phase, cycle 2 = 3 + 2·phase (continuous at 1 s), times k per column.
/// Mean over the two = 2 + 2·phase, SD (n − 1) = √2, both times k.
struct Synthetic {
  std::vector<double> time;
  Eigen::MatrixXd values;
  std::vector<mechanics::GaitWindow> cycles{{0.0, 1.0}, {1.0, 2.5}};
  Synthetic() {
    for (int i = 0; i <= 250; ++i) time.push_back(i * 0.01);
    values.resize(static_cast<Eigen::Index>(time.size()), 6);
    for (size_t r = 0; r < time.size(); ++r) {
      const double t = time[r];
      const double v = t <= 1.0 ? 1 + 2 * t : 3 + 2 * (t - 1) / 1.5;
      for (int c = 0; c < 6; ++c) values(static_cast<Eigen::Index>(r), c) = v * (c + 1) * 0.001;
    }
  }
};

}  // namespace

TEST(CycleKinematics, NormalisesEachCycleAndAveragesThemExactly) {
  const Synthetic s;
  const study::CycleCurves k = study::normaliseCycles(s.time, s.values, s.cycles, "synthetic");
  ASSERT_EQ(k.perCycle.size(), 2u);
  ASSERT_EQ(k.mean.rows(), study::kCyclePoints);
  double worst = 0;
  for (int p = 0; p < study::kCyclePoints; ++p)
    for (int c = 0; c < 6; ++c) {
      const double scale = (c + 1) * 0.001, phase = p / 100.0;
      worst = std::max({worst, std::abs(k.perCycle[0](p, c) - (1 + 2 * phase) * scale), std::abs(k.perCycle[1](p, c) - (3 + 2 * phase) * scale),
                        std::abs(k.mean(p, c) - (2 + 2 * phase) * scale), std::abs(k.sd(p, c) - std::sqrt(2.0) * scale)});
    }
  std::printf("largest difference from the known curves: %.3g\n", worst);
  EXPECT_LT(worst, 1e-14);
}

TEST(CycleKinematics, OneCycleHasNoSdAndCyclesOutsideTheDataAreErrors) {
  const Synthetic s;
  const study::CycleCurves one = study::normaliseCycles(s.time, s.values, {{0.0, 1.0}}, "synthetic");
  EXPECT_TRUE(std::isnan(one.sd(50, 0)));
  const io::Table t = study::cycleKinematicsTable(one);
  EXPECT_EQ(t.data(50, t.requireColumn("tx_sd")), 0.0);  // written as 0, the header says cycles=1
  EXPECT_EQ(t.header.at("cycles"), "1");
  EXPECT_THROW(study::normaliseCycles(s.time, s.values, {{0.0, 2.6}}, "synthetic"), InputError);
  EXPECT_THROW(study::normaliseCycles(s.time, s.values, {}, "synthetic"), InputError);
  EXPECT_THROW(study::normaliseCycles(s.time, s.values, {{1.0, 1.0}}, "synthetic"), InputError);
  const auto within = study::cyclesWithin({{-0.5, 0.5}, {0.5, 1.5}, {1.5, 2.6}}, 0.0, 2.5);
  ASSERT_EQ(within.size(), 1u);
  EXPECT_EQ(within[0].start, 0.5);
}

TEST(CycleKinematics, TableInMillimetresAndDegreesWithEveryCycle) {
  const Synthetic s;
  const study::CycleCurves k = study::normaliseCycles(s.time, s.values, s.cycles, "synthetic");
  const io::Table t = study::cycleKinematicsTable(k);
  EXPECT_EQ(t.timeLabel, "percent");
  EXPECT_TRUE(t.inDegrees);
  ASSERT_EQ(t.rows(), 101);
  EXPECT_EQ(t.time[100], 100.0);
  EXPECT_EQ(t.labels.size(), 12u + 12u);
  EXPECT_NEAR(t.data(100, t.requireColumn("tx_mean")), 4.0 * 0.001 * 1000, 1e-12);        // mm
  EXPECT_NEAR(t.data(0, t.requireColumn("rx_mean")), 2.0 * 0.004 * kRadToDeg, 1e-12);     // degrees
  EXPECT_NEAR(t.data(0, t.requireColumn("cycle2_rz")), 3.0 * 0.006 * kRadToDeg, 1e-12);
  EXPECT_EQ(t.header.at("cycle_times"), "0-1 1-2.5");
}

TEST(CycleKinematics, ReadsAReferenceInPercentOrTimeAndGivesTheRmsDifference) {
  const Synthetic s;
  const study::CycleCurves k = study::normaliseCycles(s.time, s.values, s.cycles, "synthetic");
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "myoknee-cycle-kinematics-test";
  std::filesystem::create_directories(dir);
  // The mean shifted by +1 mm in tx and +1° in rz, at every other percent point (interpolated between).
  for (const std::string first : {"percent", "time"}) {
    io::Table r = io::makeTable("fluoroscopy", {"rz", "ry", "rx", "tz", "ty", "tx"}, {});
    for (int p = 0; p <= 100; p += 2) r.time.push_back(first == "percent" ? p : 0.3 + 0.015 * p);
    r.data.resize(static_cast<Eigen::Index>(r.time.size()), 6);
    r.timeLabel = first;
    r.inDegrees = true;
    for (Eigen::Index i = 0; i < r.rows(); ++i) {
      const int p = static_cast<int>(2 * i);
      for (int c = 0; c < 6; ++c) {
        const double si = k.mean(p, c), file = c < 3 ? si * 1000 : si * kRadToDeg;
        r.data(i, 5 - c) = file + (c == 0 || c == 5 ? 1.0 : 0.0);
      }
    }
    const std::string path = (dir / (first + ".sto")).string();
    io::writeSto(r, path);
    const study::CycleReference ref = study::readCycleReference(path);
    const Eigen::VectorXd rms = study::cycleRmsDifference(k, ref);
    EXPECT_NEAR(rms[0], 0.001, 1e-12) << first;           // 1 mm
    EXPECT_NEAR(rms[5], kDegToRad, 1e-12) << first;       // 1°
    for (int c = 1; c < 5; ++c) EXPECT_NEAR(rms[c], 0.0, 1e-12) << first;
  }
  io::Table bad = io::makeTable("fluoroscopy", {"tx", "ty", "tz", "rx", "ry"}, {0, 100});
  bad.timeLabel = "percent";
  io::writeSto(bad, (dir / "bad.sto").string());
  EXPECT_THROW(study::readCycleReference((dir / "bad.sto").string()), InputError);  // rz missing
  std::filesystem::remove_all(dir);
}
