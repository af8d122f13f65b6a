#include "myoknee/io/c3d.h"

#include "myoknee/error.h"
#include "myoknee/io/c3d_export.h"
#include "myoknee/io/c3d_force_plates.h"
#include "myoknee/io/table.h"
#include "myoknee/io/trc.h"
#include "figures.h"
#include "shared_data.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>

using myoknee::InputError;
using namespace myoknee::io;
using myoknee::test::dataPath;
using myoknee::test::tempDir;

using myoknee::test::expectInputError;

namespace {

// ---- a tiny C3D writer for the synthetic files (Intel, integer data) ---------------------------

struct Writer {
  std::vector<std::uint8_t> b;
  void i8(int v) { b.push_back(static_cast<std::uint8_t>(v & 0xFF)); }
  void i16(int v) { i8(v); i8(v >> 8); }
  void f32(float f) {
    std::uint32_t u;
    std::memcpy(&u, &f, 4);
    for (int k = 0; k < 4; ++k) i8(static_cast<int>(u >> (8 * k)));
  }
  void str(const std::string& s) { b.insert(b.end(), s.begin(), s.end()); }
  void padTo(std::size_t n) { b.resize(n, 0); }
};

// One parameter record: the value bytes are given already encoded.
void record(Writer& w, const std::string& name, int gid, int type, const std::vector<int>& dims,
            const std::vector<std::uint8_t>& values, bool last = false) {
  w.i8(static_cast<int>(name.size()));
  w.i8(gid);
  w.str(name);
  w.i16(last ? 0 : static_cast<int>(2 + 2 + dims.size() + values.size() + 1));
  w.i8(type);
  w.i8(static_cast<int>(dims.size()));
  for (int d : dims) w.i8(d);
  w.b.insert(w.b.end(), values.begin(), values.end());
  w.i8(0);  // no description
}
void group(Writer& w, const std::string& name, int gid) {
  w.i8(static_cast<int>(name.size()));
  w.i8(-gid);
  w.str(name);
  w.i16(3);
  w.i8(0);
}
std::vector<std::uint8_t> i16s(const std::vector<int>& v) {
  Writer w;
  for (int x : v) w.i16(x);
  return w.b;
}
std::vector<std::uint8_t> f32s(const std::vector<float>& v) {
  Writer w;
  for (float x : v) w.f32(x);
  return w.b;
}
std::vector<std::uint8_t> chars(const std::vector<std::string>& v, std::size_t len) {
  std::vector<std::uint8_t> out;
  for (auto s : v) {
    s.resize(len, ' ');
    out.insert(out.end(), s.begin(), s.end());
  }
  return out;
}

// The synthetic trial: 2 points × 3 frames at 100 Hz (scale 0.1 mm), 2 analog channels at 200 Hz.
constexpr float kScale = 0.1f;
const int kRaw[3][2][3] = {{{100, 200, 300}, {-50, 0, 1234}}, {{110, 210, 310}, {0, 0, 0}}, {{120, 220, 320}, {-60, 10, 1240}}};
const int kAnalogRaw[3][2][2] = {{{100, -20}, {110, -22}}, {{120, -24}, {130, -26}}, {{140, -28}, {150, 30000}}};
const double kAnalogScale[2] = {0.01, -0.5}, kAnalogOffset[2] = {10, -3}, kGenScale = 2.0;

std::vector<std::uint8_t> syntheticC3d(int processor = 84) {
  Writer w;
  // Header: parameters in block 2, data from block 3.
  w.i8(2); w.i8(0x50); w.i16(2); w.i16(4); w.i16(1); w.i16(3); w.i16(0);
  w.f32(kScale); w.i16(3); w.i16(2); w.f32(100.0f);
  w.padTo(512);
  // Parameter section (one block).
  w.i8(1); w.i8(0x50); w.i8(1); w.i8(processor);
  group(w, "POINT", 1);
  record(w, "USED", 1, 2, {}, i16s({2}));
  record(w, "SCALE", 1, 4, {}, f32s({kScale}));
  record(w, "RATE", 1, 4, {}, f32s({100.0f}));
  record(w, "LABELS", 1, -1, {4, 2}, chars({"HEEL", "TOE"}, 4));
  record(w, "UNITS", 1, -1, {2}, chars({"mm"}, 2));
  group(w, "ANALOG", 2);
  record(w, "USED", 2, 2, {}, i16s({2}));
  record(w, "RATE", 2, 4, {}, f32s({200.0f}));
  record(w, "SCALE", 2, 4, {2}, f32s({static_cast<float>(kAnalogScale[0]), static_cast<float>(kAnalogScale[1])}));
  record(w, "OFFSET", 2, 2, {2}, i16s({static_cast<int>(kAnalogOffset[0]), static_cast<int>(kAnalogOffset[1])}));
  record(w, "GEN_SCALE", 2, 4, {}, f32s({static_cast<float>(kGenScale)}));
  record(w, "LABELS", 2, -1, {5, 2}, chars({"EMG1", "EMG2"}, 5));
  record(w, "UNITS", 2, -1, {1, 2}, chars({"V", "V"}, 1));
  record(w, "FORMAT", 2, -1, {6}, chars({"SIGNED"}, 6));
  record(w, "BITS", 2, 1, {}, {16});
  group(w, "EVENT", 3);
  record(w, "USED", 3, 2, {}, i16s({1}));
  record(w, "TIMES", 3, 4, {2, 1}, f32s({1.0f, 0.015f}));
  record(w, "LABELS", 3, -1, {11, 1}, chars({"Foot Strike"}, 11));
  record(w, "CONTEXTS", 3, -1, {4, 1}, chars({"Left"}, 4), true);
  w.padTo(1024);
  // Data: per frame 2 points (x, y, z, residual word), then 2 samples × 2 channels.
  for (int f = 0; f < 3; ++f) {
    for (int p = 0; p < 2; ++p) {
      for (int c = 0; c < 3; ++c) w.i16(kRaw[f][p][c]);
      const bool invalid = p == 1 && f == 1;
      w.i16(invalid ? -1 : (0x03 << 8) | (5 + f));
    }
    for (int s = 0; s < 2; ++s)
      for (int c = 0; c < 2; ++c) w.i16(kAnalogRaw[f][s][c]);
  }
  w.padTo(1536);
  return w.b;
}

std::string writeFile(const std::string& name, const std::vector<std::uint8_t>& bytes) {
  const auto path = (tempDir("c3d-" + name) / (name + ".c3d")).string();
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  return path;
}
}  // namespace

// ---- synthetic file ---------------------------------------------------------------------------

TEST(ReadC3d, SyntheticIntegerFileRoundTrips) {
  const std::string path = writeFile("synthetic", syntheticC3d());
  const C3dFile f = readC3d(path);
  EXPECT_FALSE(f.floatData);
  EXPECT_EQ(f.processorType, 84);
  EXPECT_EQ(f.firstFrame, 1);
  EXPECT_EQ(f.lastFrame, 3);
  ASSERT_EQ(f.numFrames(), 3);
  EXPECT_EQ(f.pointLabels, (std::vector<std::string>{"HEEL", "TOE"}));
  EXPECT_EQ(f.pointUnits, "mm");
  EXPECT_EQ(f.pointRate, 100.0);
  for (int r = 0; r < 3; ++r)
    for (int p = 0; p < 2; ++p) {
      if (p == 1 && r == 1) {
        EXPECT_TRUE(std::isnan(f.points(r, 3)));
        EXPECT_EQ(f.residuals(r, 1), -1.0);
        continue;
      }
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(f.points(r, 3 * p + c), kRaw[r][p][c] * kScale, 1e-5);
      EXPECT_NEAR(f.residuals(r, p), (5 + r) * kScale, 1e-6);
      EXPECT_EQ(f.cameraMasks(r, p), 3);
    }
  EXPECT_EQ(f.analogLabels, (std::vector<std::string>{"EMG1", "EMG2"}));
  EXPECT_EQ(f.analogRate, 200.0);
  EXPECT_EQ(f.analogPerFrame, 2);
  ASSERT_EQ(f.analog.rows(), 6);
  for (int r = 0; r < 3; ++r)
    for (int s = 0; s < 2; ++s)
      for (int c = 0; c < 2; ++c)
        EXPECT_NEAR(f.analog(2 * r + s, c), (kAnalogRaw[r][s][c] - kAnalogOffset[c]) * kAnalogScale[c] * kGenScale, 1e-6);
  ASSERT_EQ(f.events.size(), 1u);
  EXPECT_EQ(f.events[0].label, "Foot Strike");
  EXPECT_EQ(f.events[0].context, "Left");
  EXPECT_NEAR(f.events[0].time, 60.015, 1e-5);
  EXPECT_TRUE(f.plates.empty());
  const C3dParameter* bits = f.find("analog", "bits");
  ASSERT_NE(bits, nullptr);
  EXPECT_EQ(bits->type, 1);
  EXPECT_EQ(bits->number(0), 16.0);

  // Exports: markers in metres (with a rotation), analog channels by label.
  const MarkerTable m = c3dMarkerTable(f, parseAxisRotation("x,z,-y"));
  EXPECT_NEAR(m.xyz(2, 0), 0.012, 1e-9);
  EXPECT_NEAR(m.xyz(2, 1), 0.032, 1e-9);
  EXPECT_NEAR(m.xyz(2, 2), -0.022, 1e-9);
  EXPECT_NEAR(m.time[2], 0.02, 1e-12);
  const Table a = c3dAnalogTable(f, {"EMG2"});
  ASSERT_EQ(a.labels, (std::vector<std::string>{"EMG2"}));
  EXPECT_NEAR(a.data(5, 0), (30000 + 3) * -0.5 * 2.0, 1e-6);
  EXPECT_NEAR(a.time[5], 0.025, 1e-12);
  expectInputError([&] { c3dAnalogTable(f, {"EMG3"}); }, {"EMG3", "ANALOG:LABELS"});
}

// ---- bad input --------------------------------------------------------------------------------

TEST(ReadC3d, TruncatedParameterSectionIsAnError) {
  auto bytes = syntheticC3d();
  bytes.resize(512 + 150);
  const std::string path = writeFile("truncated-parameters", bytes);
  expectInputError([&] { readC3d(path); }, {path, "byte", "parameter section truncated"});
}

TEST(ReadC3d, DecProcessorIsUnsupported) {
  const std::string path = writeFile("dec", syntheticC3d(85));
  expectInputError([&] { readC3d(path); }, {path, "byte 515", "processor type 85 (DEC) is not supported"});
  const std::string sgi = writeFile("sgi", syntheticC3d(86));
  expectInputError([&] { readC3d(sgi); }, {"processor type 86 (MIPS/SGI)"});
}

TEST(ReadC3d, FileShorterThanItsDataIsAnError) {
  auto bytes = syntheticC3d();
  bytes.resize(1024 + 40);  // the data need 3 × (8 + 4) words = 72 bytes
  const std::string path = writeFile("short-data", bytes);
  expectInputError([&] { readC3d(path); }, {path, "byte 1024", "file ends at byte 1064", "data section"});
  expectInputError([&] { readC3d(writeFile("header-only", std::vector<std::uint8_t>(100, 0))); }, {"header"});
}

TEST(ReadC3d, ParameterPointerBeyondTheEnd) {
  auto bytes = syntheticC3d();
  bytes[0] = 40;  // parameter block 40 of a 3-block file
  const std::string path = writeFile("bad-pointer", bytes);
  expectInputError([&] { readC3d(path); }, {path, "byte 19968", "parameter section"});
}

// ---- plate equations --------------------------------------------------------------------------

TEST(C3dForcePlates, PointLoadOnTheSurfaceGivesItsCop) {
  // A force F applied at p on the surface, plate origin 40 mm below the surface centre
  // (ORIGIN = O→S = (1, 2, −40) with z down): the plate measures M_O = (p − O) × F + T ẑ.
  const Eigen::Vector3d origin(1, 2, -40), F(30, -20, 700), p(55, -80, 0);
  const double T = 1500;
  const Eigen::Vector3d M_O = (p + origin).cross(F) + Eigen::Vector3d(0, 0, T);
  const PlateSurfaceLoad l = calcPlateSurfaceLoad(F, M_O, origin, 10);
  ASSERT_TRUE(l.loaded);
  EXPECT_NEAR(l.copX, 55, 1e-9);
  EXPECT_NEAR(l.copY, -80, 1e-9);
  EXPECT_NEAR(l.freeMoment, T, 1e-9);
  const PlateSurfaceLoad small = calcPlateSurfaceLoad(Eigen::Vector3d(1, 1, 5), M_O, origin, 10);
  EXPECT_FALSE(small.loaded);
  EXPECT_EQ(small.copX, 0.0);
}

TEST(C3dForcePlates, RotationFromCorners) {
  Eigen::Matrix<double, 3, 4> c;
  c << -600, 0, 0, -600, 650, 650, -250, -250, -6, -6, -6, -6;  // plate 1 of the ps files
  const Eigen::Matrix3d R = calcPlateRotation(c);
  EXPECT_TRUE(R.isApprox(Eigen::Vector3d(-1, 1, -1).asDiagonal().toDenseMatrix(), 1e-12));
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
}

TEST(C3dExport, AxisRotationSpecs) {
  EXPECT_TRUE(parseAxisRotation("none").isIdentity());
  const Eigen::Matrix3d R = parseAxisRotation("-x,z,y");
  EXPECT_TRUE((R * Eigen::Vector3d(1, 2, 3)).isApprox(Eigen::Vector3d(-1, 3, 2)));
  EXPECT_TRUE(parseAxisRotation("yup").isApprox(parseAxisRotation("x,z,-y")));
  expectInputError([] { parseAxisRotation("x,z,y"); }, {"right-handed"});
  expectInputError([] { parseAxisRotation("x,q,z"); }, {"--rotate"});
}

// ---- the ps trials (Vicon Nexus 1.8.2, float, Intel) ------------------------------------------

namespace {

const std::vector<std::string> kPsAnalogLabels{
    "Fx1", "Fy1", "Fz1", "Mx1", "My1", "Mz1", "Fx2", "Fy2", "Fz2", "Mx2", "My2", "Mz2", "Fx3", "Fy3", "Fz3", "Mx3", "My3", "Mz3",
    "gracilis", "semimem", "bifeml", "vasmed", "vaslat", "rf", "medgas", "latgas", "tfl", "tibant", "peronl", "soleus",
    "addmag", "gmax", "gmed", "sartorius", "load cell", "goniometer"};

// The rotation that maps the ps c3d lab frame onto the ps trc/grf (OpenSim) frame.
const char* const kPsRotation = "-x,z,y";

struct PsTrial {
  const char* name;
  int first, last, markers, trcStart;
};

void checkHeader(const PsTrial& t) {
  const std::string rel = std::string("ps/c3d/") + t.name + ".c3d";
  const C3dFile f = readC3d(dataPath(rel));
  EXPECT_TRUE(f.floatData);
  EXPECT_EQ(f.processorType, 84);
  EXPECT_EQ(f.pointRate, 120.0);
  EXPECT_EQ(f.analogRate, 1200.0);
  EXPECT_EQ(f.analogPerFrame, 10);
  EXPECT_EQ(f.firstFrame, t.first);
  EXPECT_EQ(f.lastFrame, t.last);
  EXPECT_EQ(f.numFrames(), t.last - t.first + 1);
  EXPECT_EQ(static_cast<int>(f.pointLabels.size()), t.markers);
  EXPECT_EQ(f.pointUnits, "mm");
  EXPECT_EQ(f.analogLabels, kPsAnalogLabels);
  EXPECT_EQ(f.analog.rows(), 10 * f.numFrames());
  ASSERT_NE(f.find("MANUFACTURER", "SOFTWARE"), nullptr);
  EXPECT_EQ(f.find("MANUFACTURER", "SOFTWARE")->strings().at(0), "Vicon Nexus");
  ASSERT_EQ(f.plates.size(), 3u);
  for (const auto& p : f.plates) EXPECT_EQ(p.type, 2);
  EXPECT_EQ(f.plates[1].channels, (std::vector<int>{6, 7, 8, 9, 10, 11}));
  EXPECT_EQ(f.analogUnits[3], "Nmm");
  EXPECT_FALSE(f.events.empty());
}

}  // namespace

TEST(ReadC3dPs, HeaderFacts) {
  MYOKNEE_REQUIRE_DATA("ps/c3d/PS_ngait_og_ss1.c3d");
  checkHeader({"PS_ngait_og_ss1", 611, 755, 51, 618});
  checkHeader({"PS_ngait_og_ss3", 505, 648, 54, 513});
}

TEST(ReadC3dPs, MarkersMatchTheTrc) {
  MYOKNEE_REQUIRE_DATA("ps/c3d/PS_ngait_og_ss1.c3d");
  MYOKNEE_REQUIRE_DATA("ps/trc/PS_ngait_og_ss1.trc");
  for (const PsTrial t : {PsTrial{"PS_ngait_og_ss1", 611, 755, 51, 618}, PsTrial{"PS_ngait_og_ss3", 505, 648, 54, 513}}) {
    const C3dFile f = readC3d(dataPath(std::string("ps/c3d/") + t.name + ".c3d"));
    const MarkerTable c = c3dMarkerTable(f, parseAxisRotation(kPsRotation));
    const MarkerTable trc = readTrc(dataPath(std::string("ps/trc/") + t.name + ".trc"));
    const int lag = t.trcStart - f.firstFrame;
    double maxDiff = 0;
    int compared = 0, gaps = 0;
    for (std::size_t k = 0; k < trc.markers.size(); ++k) {
      const int i = c.marker(trc.markers[k]);
      ASSERT_GE(i, 0) << trc.markers[k];
      for (Eigen::Index r = 0; r < trc.xyz.rows(); ++r) {
        const Eigen::Vector3d a = trc.position(r, static_cast<int>(k)), b = c.position(r + lag, i);
        if (std::isnan(a.x()) || std::isnan(b.x())) {
          EXPECT_EQ(std::isnan(a.x()), std::isnan(b.x())) << trc.markers[k] << " row " << r;
          ++gaps;
          continue;
        }
        maxDiff = std::max(maxDiff, 1000.0 * (a - b).cwiseAbs().maxCoeff());
        ++compared;
      }
    }
    std::printf("%s: %d marker samples, %d gaps, max |trc − c3d| = %.2e mm (rotation %s)\n", t.name, compared, gaps, maxDiff, kPsRotation);
    const std::string trial = std::string(t.name).substr(std::string(t.name).size() - 3);
    MYOKNEE_FIGURE(trial + "_max_difference_mm", maxDiff);
    MYOKNEE_FIGURE(trial + "_samples", compared);
    MYOKNEE_FIGURE(trial + "_gaps", gaps);
    EXPECT_LT(maxDiff, 1e-5);  // the trc holds 5 decimals of mm: half a unit is 5e-6 mm
    EXPECT_GT(compared, 4000);
  }
}

TEST(ReadC3dPs, ForcePlatesReproduceTheGrfFiles) {
  MYOKNEE_REQUIRE_DATA("ps/c3d/PS_ngait_og_ss1.c3d");
  MYOKNEE_REQUIRE_DATA("ps/grf/PS_ngait_og_ss1_kinetics.mot");
  for (const PsTrial t : {PsTrial{"PS_ngait_og_ss1", 611, 755, 51, 618}, PsTrial{"PS_ngait_og_ss3", 505, 648, 54, 513}}) {
    const C3dFile f = readC3d(dataPath(std::string("ps/c3d/") + t.name + ".c3d"));
    const Table ours = c3dGrfTable(f, calcForcePlateLoads(f), parseAxisRotation(kPsRotation));
    const Table ref = readSto(dataPath(std::string("ps/grf/") + t.name + "_kinetics.mot"));
    ASSERT_EQ(ours.labels, ref.labels);
    const Eigen::Index lag = 10 * (t.trcStart - f.firstFrame);
    ASSERT_LE(lag + ref.rows(), ours.rows());
    for (int p = 1; p <= 3; ++p) {
      const int vy = ref.requireColumn(std::to_string(p) + "_ground_force_vy");
      double sq[9] = {0};
      int n = 0, stance = 0;
      for (Eigen::Index r = 0; r < ref.rows(); ++r) {
        const auto d = (ours.data.row(r + lag) - ref.data.row(r)).eval();
        for (int k = 0; k < 3; ++k) sq[k] += d(6 * (p - 1) + k) * d(6 * (p - 1) + k);
        sq[8] += d(18 + 3 * (p - 1) + 1) * d(18 + 3 * (p - 1) + 1);
        ++n;
        if (ref.data(r, vy) > 50) {
          for (int k = 0; k < 3; ++k) sq[3 + k] += d(6 * (p - 1) + 3 + k) * d(6 * (p - 1) + 3 + k);
          ++stance;
        }
      }
      auto rms = [](double s, int m) { return m > 0 ? std::sqrt(s / m) : 0.0; };
      std::printf("%s plate %d: RMS F (x, y=vertical, z) = %.3f %.3f %.3f N; COP (x, z) in stance (%d samples, Fy > 50 N) = %.2f %.2f mm; free torque %.4f N·m\n",
                  t.name, p, rms(sq[0], n), rms(sq[1], n), rms(sq[2], n), stance, 1000 * rms(sq[3], stance),
                  1000 * rms(sq[5], stance), rms(sq[8], n));
      const std::string key = std::string(t.name).substr(std::string(t.name).size() - 3) + "_plate" + std::to_string(p) + "_";
      MYOKNEE_FIGURE(key + "fx", rms(sq[0], n));
      MYOKNEE_FIGURE(key + "fy", rms(sq[1], n));
      MYOKNEE_FIGURE(key + "fz", rms(sq[2], n));
      MYOKNEE_FIGURE(key + "cop_x_mm", 1000 * rms(sq[3], stance));
      MYOKNEE_FIGURE(key + "cop_z_mm", 1000 * rms(sq[5], stance));
      MYOKNEE_FIGURE(key + "free_torque", rms(sq[8], n));
      // Worst over the six plates: Fx 1.30, Fy 2.26, Fz 1.20 N; COP x 3.87, z 3.17 mm; torque 0.36 N·m
      // (upstream GRF smoothing is the likely residual).
      EXPECT_LT(rms(sq[0], n), 2.0);
      EXPECT_LT(rms(sq[1], n), 2.6);
      EXPECT_LT(rms(sq[2], n), 1.8);
      EXPECT_LT(rms(sq[3], stance), 4.5e-3);  // m
      EXPECT_LT(rms(sq[5], stance), 4e-3);
      EXPECT_LT(rms(sq[8], n), 0.45);
    }
  }
}
