// Gait events from the vertical ground reaction force (mechanics/gait_events.h): synthetic force
// curves with known events (clean, chattering at the threshold, spiking, dipping), the plates of an
// ExternalLoads summed per foot, the stance and cycle windows and the choice among them.
#include "myoknee/mechanics/gait_events.h"

#include "figures.h"
#include "shared_data.h"

#include "myoknee/io/c3d.h"
#include "myoknee/io/c3d_export.h"
#include "myoknee/io/c3d_force_plates.h"
#include "myoknee/io/table.h"

#include <gtest/gtest.h>

#include <cmath>

namespace myoknee {
namespace {

using mechanics::GaitEventSettings;
using mechanics::GaitWindowKind;

constexpr double kRate = 1200;  // Hz, as the DM and PS plates
constexpr double kPi = 3.14159265358979323846;

std::vector<double> timeAxis(double start, double end) {
  std::vector<double> t;
  for (int k = 0; start + k / kRate <= end + 1e-12; ++k) t.push_back(start + k / kRate);
  return t;
}

/// A stance of `peak` N as a half sine over [strike0, strike0 + duration]; zero elsewhere.
void addStance(const std::vector<double>& t, Eigen::VectorXd& f, double strike0, double duration, double peak) {
  for (size_t k = 0; k < t.size(); ++k)
    if (t[k] > strike0 && t[k] < strike0 + duration) f[static_cast<Eigen::Index>(k)] += peak * std::sin(kPi * (t[k] - strike0) / duration);
}

/// The times the half sine crosses 15 N (its exact strike and off under the default threshold).
std::pair<double, double> exactCrossings(double strike0, double duration, double peak, double threshold = 15) {
  const double a = duration / kPi * std::asin(threshold / peak);
  return {strike0 + a, strike0 + duration - a};
}

TEST(GaitEvents, CleanStancesGiveTheThresholdCrossings) {
  const auto t = timeAxis(0, 3);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(t.size()));
  const double strikes[] = {0.3017, 1.4123, 2.5}, duration = 0.62, peak = 750;
  for (double s : strikes) addStance(t, f, s, std::min(duration, 2.95 - s), peak);
  const auto e = mechanics::detectFootContacts(t, f);
  ASSERT_EQ(e.contacts.size(), 3u);
  double worst = 0;
  for (int i = 0; i < 2; ++i) {
    const auto [strike, off] = exactCrossings(strikes[i], duration, peak);
    worst = std::max({worst, std::abs(e.contacts[i].strike - strike), std::abs(e.contacts[i].off - off)});
    EXPECT_NEAR(e.contacts[i].peak, peak, 0.05);
  }
  // Linear interpolation between 1200 Hz samples of a half sine: well within a sample (0.83 ms).
  std::printf("largest event error against the exact crossing: %.3g s\n", worst);
  EXPECT_LT(worst, 2e-6);
  EXPECT_EQ(e.strikes().size(), 3u);
  EXPECT_EQ(e.offs().size(), 3u);
  EXPECT_DOUBLE_EQ(e.start, 0);
  EXPECT_NEAR(e.end, 3, 1e-9);
  // A higher threshold moves both events inwards, by the half sine's own crossings.
  GaitEventSettings s;
  s.threshold = 100;
  const auto high = mechanics::detectFootContacts(t, f, s);
  ASSERT_EQ(high.contacts.size(), 3u);
  EXPECT_NEAR(high.contacts[0].strike, exactCrossings(strikes[0], duration, peak, 100).first, 1e-5);
  EXPECT_NEAR(high.contacts[0].off, exactCrossings(strikes[0], duration, peak, 100).second, 1e-5);
}

/// Chatter of ±amplitude N alternating every `period` samples, over [from, to].
void addChatter(const std::vector<double>& t, Eigen::VectorXd& f, double from, double to, double amplitude, int period) {
  for (size_t k = 0; k < t.size(); ++k)
    if (t[k] >= from && t[k] <= to) f[static_cast<Eigen::Index>(k)] += (k / static_cast<size_t>(period)) % 2 ? amplitude : -amplitude;
}

TEST(GaitEvents, ChatterAtTheThresholdSpikesAndDipsAreIgnored) {
  const auto t = timeAxis(0, 2);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(t.size()));
  const double strike0 = 0.4, duration = 0.7, peak = 700;
  addStance(t, f, strike0, duration, peak);
  const auto [strike, off] = exactCrossings(strike0, duration, peak);
  // Around the strike and the off the force hovers ±8 N about its curve, flipping every 2 samples
  // (so it crosses 15 N several times within a few ms of each event).
  addChatter(t, f, strike - 0.004, strike + 0.004, 8, 2);
  addChatter(t, f, off - 0.004, off + 0.004, 8, 2);
  // Spikes on the unloaded plate: 1 sample of 120 N, and 5 ms of 40 N.
  f[static_cast<Eigen::Index>(0.2 * kRate)] = 120;
  for (int k = 0; k < 6; ++k) f[static_cast<Eigen::Index>(1.5 * kRate) + k] = 40;
  // A dip to 0 N for 4 ms in mid-stance (a plate glitch).
  for (int k = 0; k < 5; ++k) f[static_cast<Eigen::Index>(0.75 * kRate) + k] = 0;

  const auto naive = mechanics::detectFootContacts(t, f, GaitEventSettings{15, 0});
  EXPECT_EQ(MYOKNEE_FIGURE("contacts_without_min_duration", static_cast<double>(naive.contacts.size())), 7);

  const auto e = mechanics::detectFootContacts(t, f);
  ASSERT_EQ(e.contacts.size(), 1u);
  // The strike and the off fall at one of the crossings within the chatter, ±4 ms of the clean ones.
  std::printf("strike %.4f (clean %.4f), off %.4f (clean %.4f)\n", e.contacts[0].strike, strike, e.contacts[0].off, off);
  EXPECT_NEAR(e.contacts[0].strike, strike, 0.0042);
  EXPECT_NEAR(e.contacts[0].off, off, 0.0042);
  // A 3 ms minimum keeps the 4 ms dip (the stance split in two) and the 5 ms spike, not the chatter
  // (runs of 2 samples) nor the 1-sample spike: three contacts.
  const auto shortMin = mechanics::detectFootContacts(t, f, GaitEventSettings{15, 0.003});
  EXPECT_EQ(shortMin.contacts.size(), 3u);
}

TEST(GaitEvents, ContactsAtTheDataEdgesHaveNoStrikeOrNoOff) {
  const auto t = timeAxis(0, 1.5);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(t.size()));
  addStance(t, f, -0.3, 0.6, 700);  // under way at t = 0
  addStance(t, f, 1.1, 0.6, 700);   // under way at the end
  const auto e = mechanics::detectFootContacts(t, f);
  ASSERT_EQ(e.contacts.size(), 2u);
  EXPECT_TRUE(std::isnan(e.contacts[0].strike));
  EXPECT_NEAR(e.contacts[0].off, exactCrossings(-0.3, 0.6, 700).second, 2e-6);
  EXPECT_NEAR(e.contacts[1].strike, exactCrossings(1.1, 0.6, 700).first, 2e-6);
  EXPECT_TRUE(std::isnan(e.contacts[1].off));
  EXPECT_EQ(e.strikes().size(), 1u);
  EXPECT_EQ(e.offs().size(), 1u);
  EXPECT_TRUE(mechanics::gaitWindows(e.strikes(), e.offs(), GaitWindowKind::Stance).empty());
  // A strike 10 ms after the data's start is not confirmed (the unloaded run before it is shorter
  // than 20 ms): the contact counts as under way at the start.
  Eigen::VectorXd late = Eigen::VectorXd::Zero(f.size());
  addStance(t, late, 0.01 - exactCrossings(0, 0.6, 700).first, 0.6, 700);
  const auto l = mechanics::detectFootContacts(t, late);
  ASSERT_EQ(l.contacts.size(), 1u);
  EXPECT_TRUE(std::isnan(l.contacts[0].strike));
  // Never above the threshold: no contact.
  EXPECT_TRUE(mechanics::detectFootContacts(t, Eigen::VectorXd::Constant(f.size(), 14.9)).contacts.empty());
}

TEST(GaitEvents, BadForcesAreInputErrors) {
  const auto t = timeAxis(0, 0.1);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(t.size()));
  f[3] = std::nan("");
  test::expectInputError([&] { mechanics::detectFootContacts(t, f); }, {"NaN at 0.0025"});
  test::expectInputError([&] { mechanics::detectFootContacts(t, Eigen::VectorXd::Zero(3)); }, {"times and 3 force values"});
  test::expectInputError([&] { mechanics::detectFootContacts(t, Eigen::VectorXd::Zero(f.size()), GaitEventSettings{15, -1}); },
                         {"minimum duration"});
}

TEST(GaitEvents, StanceAndCycleWindowsAndTheChoiceAmongThem) {
  const std::vector<double> strikes{1.0, 2.1, 3.2, 4.3}, offs{0.4, 1.6, 2.7, 3.8};
  const auto stance = mechanics::gaitWindows(strikes, offs, GaitWindowKind::Stance);
  ASSERT_EQ(stance.size(), 3u);  // the last strike has no off
  EXPECT_DOUBLE_EQ(stance[1].start, 2.1);
  EXPECT_DOUBLE_EQ(stance[1].end, 2.7);
  const auto cycle = mechanics::gaitWindows(strikes, offs, GaitWindowKind::Cycle);
  ASSERT_EQ(cycle.size(), 3u);
  EXPECT_DOUBLE_EQ(cycle[2].start, 3.2);
  EXPECT_DOUBLE_EQ(cycle[2].end, 4.3);
  // A strike without an off before the next strike (a missed event) has no stance.
  EXPECT_EQ(mechanics::gaitWindows({1.0, 2.1}, {2.5}, GaitWindowKind::Stance).size(), 1u);

  // Coordinates over 1.5–4.0 s: the stances within are 2.1–2.7 and 3.2–3.8, the cycle 2.1–3.2.
  mechanics::GaitWindowChoice c;
  auto w = mechanics::chooseGaitWindow(stance, GaitWindowKind::Stance, c, 1.5, 4.0, 0.01, "t");
  EXPECT_DOUBLE_EQ(w.start, 2.1);
  c.index = 2;
  w = mechanics::chooseGaitWindow(stance, GaitWindowKind::Stance, c, 1.5, 4.0, 0.01, "t");
  EXPECT_DOUBLE_EQ(w.start, 3.2);
  EXPECT_DOUBLE_EQ(w.end, 3.8);
  c.index = 3;
  test::expectInputError([&] { mechanics::chooseGaitWindow(stance, GaitWindowKind::Stance, c, 1.5, 4.0, 0.01, "trial x, right foot"); },
                         {"trial x, right foot: 2 stance windows within the coordinates' 1.5000–4.0000 s", "no window 3"});
  c.at = 3.0;  // a time hint: the cycle containing 3.0 s
  w = mechanics::chooseGaitWindow(cycle, GaitWindowKind::Cycle, c, 1.5, 4.0, 0.01, "t");
  EXPECT_DOUBLE_EQ(w.start, 2.1);
  EXPECT_DOUBLE_EQ(w.end, 3.2);
  c.at = 3.0;
  test::expectInputError([&] { mechanics::chooseGaitWindow(stance, GaitWindowKind::Stance, c, 1.5, 4.0, 0.01, "t"); },
                         {"no stance window contains 3.0000 s"});
  // Within the slack a window is taken and clamped to the coordinates.
  c = {};
  w = mechanics::chooseGaitWindow(stance, GaitWindowKind::Stance, c, 2.105, 4.0, 0.01, "t");
  EXPECT_DOUBLE_EQ(w.start, 2.105);
  // One strike: no cycle, and the message says why.
  test::expectInputError([&] { mechanics::chooseGaitWindow(mechanics::gaitWindows({2.4}, {3.1}, GaitWindowKind::Cycle), GaitWindowKind::Cycle, c,
                                                           0.7, 3.9, 0.01, "t"); },
                         {"a cycle needs two strikes of the foot"});
  EXPECT_EQ(mechanics::parseGaitWindowKind("cycle", "window"), GaitWindowKind::Cycle);
  test::expectInputError([] { mechanics::parseGaitWindowKind("swing", "window"); }, {"window=\"swing\": expected stance or cycle"});
}

/// Three plates in an ExternalLoads built in code: plates 2 and 3 on the right foot, 1 on the left.
io::ExternalLoads threePlates(const std::vector<double>& t, const Eigen::VectorXd& f1, const Eigen::VectorXd& f2, const Eigen::VectorXd& f3) {
  io::ExternalLoads loads;
  loads.file = "synthetic_external_loads.xml";
  loads.data.time = t;
  const Eigen::VectorXd* plates[] = {&f1, &f2, &f3};
  loads.data.data = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(t.size()), 18);
  for (int p = 0; p < 3; ++p) {
    const std::string id = "ground_force_" + std::to_string(p + 1);
    for (const char* c : {"_vx", "_vy", "_vz", "_px", "_py", "_pz"}) loads.data.labels.push_back(id + c);
    loads.data.data.col(6 * p + 1) = *plates[p];
    io::ExternalForceSpec s;
    s.name = "FP" + std::to_string(p + 1);
    s.appliedToBody = p == 0 ? "calcn_l" : "calcn_r";
    s.forceIdentifier = id + "_v";
    s.pointIdentifier = id + "_p";
    loads.forces.push_back(s);
  }
  io::resolveExternalForceColumns(loads);
  return loads;
}

TEST(GaitEvents, ThePlatesOfAFootAreSummed) {
  const auto t = timeAxis(0, 2.5);
  const auto n = static_cast<Eigen::Index>(t.size());
  Eigen::VectorXd f1 = Eigen::VectorXd::Zero(n), f2 = Eigen::VectorXd::Zero(n), f3 = Eigen::VectorXd::Zero(n);
  addStance(t, f1, 0.9, 0.65, 720);
  // The right foot's first stance straddles plates 2 and 3 (each carries part of it, each alone
  // below 15 N at the strike); its second is on plate 3 alone.
  addStance(t, f2, 0.3, 0.66, 300);
  addStance(t, f3, 0.3, 0.66, 420);
  addStance(t, f3, 1.5, 0.66, 720);
  const auto loads = threePlates(t, f1, f2, f3);
  const auto force = mechanics::footVerticalForce(loads, "calcn_r");
  EXPECT_EQ(force.forces, (std::vector<std::string>{"FP2", "FP3"}));
  const auto e = mechanics::footEventsFromLoads(loads, "calcn_r", {}, "right foot");
  ASSERT_EQ(e.contacts.size(), 2u);
  EXPECT_NEAR(e.contacts[0].strike, exactCrossings(0.3, 0.66, 720).first, 2e-6);
  EXPECT_NEAR(e.contacts[1].strike, exactCrossings(1.5, 0.66, 720).first, 2e-6);
  const auto cycle = mechanics::gaitWindowFromLoads(loads, "calcn_r", GaitWindowKind::Cycle, {}, {}, 0, 2.5, 0.01, "right foot");
  EXPECT_NEAR(cycle.start, e.contacts[0].strike, 1e-12);
  EXPECT_NEAR(cycle.end, e.contacts[1].strike, 1e-12);
  // The left foot has one stance and no cycle: the message names the file, the foot and its events.
  test::expectInputError([&] { mechanics::gaitWindowFromLoads(loads, "calcn_l", GaitWindowKind::Cycle, {}, {}, 0, 2.5, 0.01, "trial s, left foot"); },
                         {"synthetic_external_loads.xml", "trial s, left foot", "a cycle needs two strikes", "strikes 0.9"});
  // A foot that never loads its plate, and a body no force is applied to.
  const auto quiet = threePlates(t, Eigen::VectorXd::Constant(n, 3.0), f2, f3);
  test::expectInputError([&] { mechanics::footEventsFromLoads(quiet, "calcn_l", {}, "trial s, left foot (calcn_l)"); },
                         {"synthetic_external_loads.xml", "trial s, left foot (calcn_l)", "never loads its plates", "FP1", "3.0 N", "15 N"});
  test::expectInputError([&] { mechanics::footVerticalForce(loads, "foot_r"); },
                         {"synthetic_external_loads.xml", "an ExternalForce applied to foot_r", "calcn_l, calcn_r"});
  auto body = loads;
  body.forces[1].forceExpressedIn = "calcn_r";
  test::expectInputError([&] { mechanics::footVerticalForce(body, "calcn_r"); }, {"ExternalForce FP2", "force_expressed_in_body ground"});
}

// ---- real data -------------------------------------------------------------------------------

mechanics::FootEvents footEventsOf(const std::string& xml, const std::string& body) {
  return mechanics::footEventsFromLoads(io::readExternalLoads(test::dataPath(xml)), body, {}, body);
}

// DM's treadmill trial tmf_slow1 (plate 2 = the right belt): the right heel strikes against the
// times upstream (OpenSim JAM) cut its gait cycles at, listed in the shared data's README to the ms.
TEST(GaitEventsData, DmTreadmillStrikesMatchUpstream) {
  MYOKNEE_REQUIRE_DATA("dm/trials/DM_ngait_tmf_slow1_external_loads.xml");
  const auto e = footEventsOf("dm/trials/DM_ngait_tmf_slow1_external_loads.xml", "calcn_r");
  const std::vector<double> upstream{0.715, 2.304, 3.871, 5.463, 6.935, 8.498, 10.130, 11.640, 13.112, 14.568, 16.159};
  const auto strikes = e.strikes();
  ASSERT_EQ(strikes.size(), upstream.size());
  double worst = 0;
  for (size_t i = 0; i < strikes.size(); ++i) {
    std::printf("strike %zu: %.4f s (upstream %.3f)\n", i + 1, strikes[i], upstream[i]);
    worst = std::max(worst, std::abs(strikes[i] - upstream[i]));
  }
  // In 1200 Hz samples (0.833 ms): the upstream times are given to the ms.
  MYOKNEE_FIGURE("largest_strike_difference_ms", 1000 * worst);
  EXPECT_LT(worst, 1.0e-3);
  EXPECT_EQ(mechanics::gaitWindows(strikes, e.offs(), GaitWindowKind::Cycle).size(), 10u);
  EXPECT_EQ(mechanics::gaitWindows(strikes, e.offs(), GaitWindowKind::Stance).size(), 10u);  // the 11th runs past the data
  // The left belt: a step between each pair of right strikes.
  const auto left = footEventsOf("dm/trials/DM_ngait_tmf_slow1_external_loads.xml", "calcn_l").strikes();
  ASSERT_EQ(left.size(), 10u);
  for (size_t i = 0; i < left.size(); ++i) EXPECT_TRUE(left[i] > strikes[i] && left[i] < strikes[i + 1]) << i;
}

// DM overground: og1's right foot loads plate 1 once (a stance, no cycle); og3's loads plates 2 and
// 3 (a stance on each: one cycle). The right strikes lie within a 120 Hz frame of the first row of
// the trials' EMG, which the source cut at the right heel strike.
TEST(GaitEventsData, DmOvergroundRightStance) {
  MYOKNEE_REQUIRE_DATA("dm/trials/DM_ngait_og3_emg.sto");
  const auto og1 = footEventsOf("dm/trials/DM_ngait_og1_external_loads.xml", "calcn_r");
  ASSERT_EQ(og1.contacts.size(), 1u);
  std::printf("og1 right stance %.4f–%.4f s\n", og1.contacts[0].strike, og1.contacts[0].off);
  EXPECT_NEAR(MYOKNEE_FIGURE("og1_right_strike", og1.contacts[0].strike), 2.4056, 1e-4);
  EXPECT_NEAR(MYOKNEE_FIGURE("og1_right_off", og1.contacts[0].off), 3.1294, 1e-4);
  const double og1Emg = og1.contacts[0].strike - io::readSto(test::dataPath("dm/trials/DM_ngait_og1_emg.sto")).time.front();
  EXPECT_LT(std::abs(MYOKNEE_FIGURE("og1_strike_minus_emg_start_ms", 1000 * og1Emg)), 1000.0 / 120);
  test::expectInputError(
      [&] {
        mechanics::gaitWindowFromLoads(io::readExternalLoads(test::dataPath("dm/trials/DM_ngait_og1_external_loads.xml")), "calcn_r",
                                       GaitWindowKind::Cycle, {}, {}, 0.75, 3.917, 0.0125, "trial og1, right foot (calcn_r)");
      },
      {"DM_ngait_og1_external_loads.xml", "trial og1, right foot (calcn_r)", "a cycle needs two strikes of the foot", "strikes 2.4056"});

  const auto og3 = footEventsOf("dm/trials/DM_ngait_og3_external_loads.xml", "calcn_r");
  ASSERT_EQ(og3.contacts.size(), 2u);
  std::printf("og3 right stances %.4f–%.4f, %.4f–%.4f s\n", og3.contacts[0].strike, og3.contacts[0].off, og3.contacts[1].strike,
              og3.contacts[1].off);
  EXPECT_NEAR(MYOKNEE_FIGURE("og3_right_strike", og3.contacts[0].strike), 2.4772, 1e-4);
  EXPECT_NEAR(MYOKNEE_FIGURE("og3_right_off", og3.contacts[0].off), 3.2960, 1e-4);
  EXPECT_NEAR(MYOKNEE_FIGURE("og3_right_next_strike", og3.contacts[1].strike), 3.7374, 1e-4);
  const double og3Emg = og3.contacts[0].strike - io::readSto(test::dataPath("dm/trials/DM_ngait_og3_emg.sto")).time.front();
  EXPECT_LT(std::abs(MYOKNEE_FIGURE("og3_strike_minus_emg_start_ms", 1000 * og3Emg)), 1000.0 / 120);
  // og3's left plate 1 has single-sample spikes after its stance (3.93 s, 4.29 s, 4.52 s): one contact.
  const auto og3left = footEventsOf("dm/trials/DM_ngait_og3_external_loads.xml", "calcn_l");
  ASSERT_EQ(og3left.contacts.size(), 1u);
  EXPECT_NEAR(og3left.contacts[0].strike, 3.1167, 1e-3);
}

// PS ss1 (left knee): the GRF file starts within the left stance (49.6 N at t = 0), so the plates
// give its toe-off only; the .c3d's own plate channels start 7 frames earlier and give both events.
// Both against the .c3d's Left Foot Strike / Foot Off events (marked on the 120 Hz frames).
TEST(GaitEventsData, PsAgainstTheC3dEvents) {
  MYOKNEE_REQUIRE_DATA("ps/c3d/PS_ngait_og_ss1.c3d");
  const io::C3dFile c3d = io::readC3d(test::dataPath("ps/c3d/PS_ngait_og_ss1.c3d"));
  double strikeEvent = NAN, offEvent = NAN;
  for (const auto& ev : c3d.events)
    if (ev.context == "Left" && ev.label == "Foot Strike" && std::isnan(strikeEvent)) strikeEvent = ev.time;
    else if (ev.context == "Left" && ev.label == "Foot Off" && std::isnan(offEvent)) offEvent = ev.time;
  ASSERT_TRUE(std::isfinite(strikeEvent) && std::isfinite(offEvent));
  // GRF file: t = 0 at c3d frame 618 (event time (618 − 1) / 120 s).
  const auto grf = footEventsOf("ps/grf/PS_ngait_og_ss1_External_Forces.xml", "calcn_l");
  ASSERT_EQ(grf.contacts.size(), 1u);
  EXPECT_TRUE(std::isnan(grf.contacts[0].strike));
  const double offGrf = grf.contacts[0].off - (offEvent - 617.0 / 120);
  // The .c3d's plates: t = 0 at its first frame.
  const auto plates = io::calcForcePlateLoads(c3d);
  std::vector<io::PlateFootAssignment> feet(plates.size());
  for (size_t p = 0; p < plates.size(); ++p) feet[p].plate = static_cast<int>(p + 1);
  feet[0].side = "left";
  io::ExternalLoads ext = io::externalLoadsForPlates(feet, "calcn_l", "calcn_r");
  ext.file = c3d.source;
  ext.data = io::c3dGrfTable(c3d, plates, io::parseAxisRotation("-x,z,y"));
  io::resolveExternalForceColumns(ext);
  const auto fromC3d = mechanics::footEventsFromLoads(ext, "calcn_l", {}, "left foot");
  ASSERT_EQ(fromC3d.contacts.size(), 1u);
  const double atZero = (c3d.firstFrame - 1) / c3d.pointRate;
  const double strikeC3d = fromC3d.contacts[0].strike + atZero - strikeEvent, offC3d = fromC3d.contacts[0].off + atZero - offEvent;
  std::printf("c3d events: Left Foot Strike %.4f s, Foot Off %.4f s; from the plates − event: GRF file off %+.4f s; c3d plates strike %+.4f s, off %+.4f s\n",
              strikeEvent, offEvent, offGrf, strikeC3d, offC3d);
  // The plates' events come about a frame (8.3 ms) before the events marked in the .c3d.
  EXPECT_NEAR(MYOKNEE_FIGURE("ps_ss1_strike_minus_event_ms", 1000 * strikeC3d), -7.7, 0.5);
  EXPECT_NEAR(MYOKNEE_FIGURE("ps_ss1_off_minus_event_ms", 1000 * offC3d), -9.8, 0.5);
  // The GRF file is the .c3d's plates processed upstream, zeroed below about 20 N (21.9 N, then 0
  // at 0.7042 s): its 15 N crossing, interpolated across that step, comes 3.3 ms (4 samples) before
  // the raw channels' one.
  EXPECT_NEAR(MYOKNEE_FIGURE("ps_ss1_grf_file_off_minus_event_ms", 1000 * offGrf), -13.1, 0.5);
}

}  // namespace
}  // namespace myoknee
