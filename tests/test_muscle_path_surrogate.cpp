// Polynomial path surrogates: internal consistency (moment arm = −dL/dq of the polynomial) and the
// error against the exact paths of P1_lenhart2015 (12-DoF knee, dm-bouncy IK) and GC5 (couplers, ps IK).
#include "myoknee/io/osim.h"
#include "myoknee/io/table.h"
#include "myoknee/mechanics/kinematics.h"
#include "myoknee/model/data.h"
#include "myoknee/muscle/path.h"
#include "myoknee/muscle/path_surrogate.h"
#include "myoknee/muscle/path_trial.h"
#include "cli_runner.h"
#include "figures.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <algorithm>

using namespace myoknee;

namespace {

struct Fitted {
  std::unique_ptr<const model::Model> model;
  Eigen::MatrixXd Q;
  muscle::MusclePathSurrogates surrogates;
};

Fitted fit(const std::string& osim, const std::string& ik) {
  Fitted f;
  f.model = model::compile(io::readOsim(test::dataPath(osim)));
  f.Q = mechanics::coordinatesFromTable(*f.model, io::readSto(test::dataPath(ik)));
  model::Data data(*f.model);
  f.surrogates = muscle::fitMusclePathSurrogates(*f.model, data, f.Q);
  return f;
}

/// Worst errors over a set of muscles (all when `only` is empty).
muscle::SurrogateError worstOf(const Fitted& f, const std::vector<int>& muscles, std::string* worstMuscle = nullptr) {
  muscle::SurrogateError w;
  for (int m : muscles) {
    const auto& e = f.surrogates.paths[m].validation;
    if (worstMuscle && e.lengthRms > w.lengthRms) *worstMuscle = f.model->muscles()[m].name;
    w.lengthRms = std::max(w.lengthRms, e.lengthRms);
    w.lengthMax = std::max(w.lengthMax, e.lengthMax);
    w.momentArmRms = std::max(w.momentArmRms, e.momentArmRms);
    w.momentArmMax = std::max(w.momentArmMax, e.momentArmMax);
    w.translationalRms = std::max(w.translationalRms, e.translationalRms);
    w.translationalMax = std::max(w.translationalMax, e.translationalMax);
  }
  return w;
}

void print(const char* label, const muscle::SurrogateError& e) {
  std::printf("  %s: length RMS %.3g mm (max %.3g); rotational moment arm RMS %.3g mm (max %.3g); "
              "translational dL/dq RMS %.3g (max %.3g)\n",
              label, 1e3 * e.lengthRms, 1e3 * e.lengthMax, 1e3 * e.momentArmRms, 1e3 * e.momentArmMax, e.translationalRms,
              e.translationalMax);
}

/// Muscles spanning a coordinate whose name starts with one of the prefixes.
std::vector<int> musclesSpanning(const Fitted& f, const std::vector<std::string>& prefixes) {
  std::vector<int> out;
  for (size_t m = 0; m < f.surrogates.paths.size(); ++m) {
    bool spans = false;
    for (auto c : f.surrogates.paths[m].coordinates)
      for (const auto& p : prefixes) spans |= f.model->coordinate(c).name.rfind(p, 0) == 0;
    if (spans) out.push_back(static_cast<int>(m));
  }
  return out;
}

/// Prints and records the fit summary, and the held-out errors of all muscles and of the knee muscles.
void report(const Fitted& f, const char* label, const std::vector<int>& knee) {
  int maxTerms = 0, maxCoords = 0, totalTerms = 0;
  std::vector<int> all(f.surrogates.paths.size());
  for (size_t m = 0; m < all.size(); ++m) {
    all[m] = static_cast<int>(m);
    maxTerms = std::max(maxTerms, f.surrogates.paths[m].numTerms());
    totalTerms += f.surrogates.paths[m].numTerms();
    maxCoords = std::max(maxCoords, static_cast<int>(f.surrogates.paths[m].coordinates.size()));
  }
  std::string worst;
  const auto w = worstOf(f, all, &worst);
  std::printf("%s: %zu muscles, %d exact samples, up to %d coordinates / %d terms; held-out worst over muscles:\n", label,
              all.size(), f.surrogates.samples, maxCoords, maxTerms);
  print(("all (worst length: " + worst + ")").c_str(), w);
  const auto k = worstOf(f, knee);
  print((std::to_string(knee.size()) + " knee-spanning").c_str(), k);
  // The second-worst held-out length RMS (every muscle but the worst).
  double second = 0;
  std::string secondName;
  for (size_t m = 0; m < all.size(); ++m)
    if (f.model->muscles()[m].name != worst && f.surrogates.paths[m].validation.lengthRms > second)
      second = f.surrogates.paths[m].validation.lengthRms, secondName = f.model->muscles()[m].name;
  std::printf("  %d terms in all; the next-worst held-out length RMS %.3g mm (%s)\n", totalTerms, 1e3 * second, secondName.c_str());
  MYOKNEE_FIGURE("muscles", all.size());
  MYOKNEE_FIGURE("samples", f.surrogates.samples);
  MYOKNEE_FIGURE("max_coordinates", maxCoords);
  MYOKNEE_FIGURE("max_terms", maxTerms);
  MYOKNEE_FIGURE("total_terms", totalTerms);
  MYOKNEE_FIGURE("worst_length_rms_mm", 1e3 * w.lengthRms);
  MYOKNEE_FIGURE("worst_length_max_mm", 1e3 * w.lengthMax);
  MYOKNEE_FIGURE("next_worst_length_rms_mm", 1e3 * second);
  MYOKNEE_FIGURE("knee_length_rms_mm", 1e3 * k.lengthRms);
  MYOKNEE_FIGURE("knee_length_max_mm", 1e3 * k.lengthMax);
  MYOKNEE_FIGURE("knee_moment_arm_rms_mm", 1e3 * k.momentArmRms);
  MYOKNEE_FIGURE("knee_moment_arm_max_mm", 1e3 * k.momentArmMax);
  MYOKNEE_FIGURE("knee_translational_rms", k.translationalRms);
  MYOKNEE_FIGURE("knee_translational_max", k.translationalMax);
}

/// Surrogate against the exact path at every trial frame (not only the fitted ones).
muscle::SurrogateError errorOverTrial(const Fitted& f, const std::vector<int>& muscles) {
  model::Data data(*f.model);
  const muscle::MusclePathTrial exact = muscle::calcMusclePathTrial(*f.model, data, f.Q, Eigen::MatrixXd(), true);
  muscle::SurrogateWorkspace work;
  work.reserve(f.surrogates);
  muscle::SurrogateError e;
  for (int m : muscles) {
    const auto& p = f.surrogates.paths[m];
    Eigen::VectorXd r(p.coordinates.size());
    for (Eigen::Index row = 0; row < f.Q.rows(); ++row) {
      Eigen::VectorXd q = f.Q.row(row).transpose();
      mechanics::applyCouplers(*f.model, q);
      e.lengthMax = std::max(e.lengthMax, std::abs(muscle::calcSurrogateLength(p, q, work, r) - exact.length(row, m)));
      for (size_t k = 0; k < p.coordinates.size(); ++k) {
        const auto it = std::find(exact.coordinates.begin(), exact.coordinates.end(), p.coordinates[k]);
        EXPECT_NE(it, exact.coordinates.end());
        if (it == exact.coordinates.end()) continue;
        const double dr = std::abs(r[k] - exact.momentArm[it - exact.coordinates.begin()](row, m));
        double& worst = p.translational[k] ? e.translationalMax : e.momentArmMax;
        worst = std::max(worst, dr);
      }
    }
  }
  return e;
}

}  // namespace

TEST(PathSurrogate, MomentArmIsMinusDerivativeOfThePolynomial) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/model/P1_lenhart2015.osim");
  const Fitted f = fit("dm-bouncy/model/P1_lenhart2015.osim", "dm-bouncy/trial/DM_bouncy1_1_IK.mot");
  muscle::SurrogateWorkspace work;
  work.reserve(f.surrogates);
  double worst = 0;
  for (const auto& p : f.surrogates.paths) {
    Eigen::VectorXd q = f.Q.row(40).transpose(), r(p.coordinates.size()), none;
    muscle::calcSurrogateLength(p, q, work, r);
    for (size_t k = 0; k < p.coordinates.size(); ++k) {
      const double h = 1e-6;
      Eigen::VectorXd qp = q, qm = q;
      qp[p.coordinates[k].value] += h;
      qm[p.coordinates[k].value] -= h;
      const double d = (muscle::calcSurrogateLength(p, qp, work, none) - muscle::calcSurrogateLength(p, qm, work, none)) / (2 * h);
      worst = std::max(worst, std::abs(r[k] + d));
    }
  }
  std::printf("surrogate moment arm vs −dL/dq of the polynomial: %.3g m\n", worst);
  MYOKNEE_FIGURE("max_difference", worst);
  EXPECT_LT(worst, 1e-9);  // 2.1e-10
}

TEST(PathSurrogate, Lenhart2015MatchesExactPaths) {
  MYOKNEE_REQUIRE_DATA("dm-bouncy/model/P1_lenhart2015.osim");
  const Fitted f = fit("dm-bouncy/model/P1_lenhart2015.osim", "dm-bouncy/trial/DM_bouncy1_1_IK.mot");
  const auto knee = musclesSpanning(f, {"knee_", "pf_"});
  EXPECT_EQ(knee.size(), 13u);
  report(f, "P1_lenhart2015 (dm-bouncy)", knee);
  const auto trial = errorOverTrial(f, knee);
  std::printf("  knee-spanning muscles at all 97 IK frames: length max %.3g mm, rotational moment arm max %.3g mm, "
              "translational max %.3g\n", 1e3 * trial.lengthMax, 1e3 * trial.momentArmMax, trial.translationalMax);
  MYOKNEE_FIGURE("trial_length_max_mm", 1e3 * trial.lengthMax);
  MYOKNEE_FIGURE("trial_moment_arm_max_mm", 1e3 * trial.momentArmMax);
  MYOKNEE_FIGURE("trial_translational_max", trial.translationalMax);
  // The knee muscles fit to a small fraction of a millimetre. Achieved: held-out length RMS
  // 0.062 mm, moment arm RMS 0.16 mm; at the trial's frames length 0.047 mm, moment arm 0.44 mm,
  // translational 0.0076.
  const auto w = worstOf(f, knee);
  EXPECT_LT(w.lengthRms, 1e-4);
  EXPECT_LT(w.momentArmRms, 3e-4);
  EXPECT_LT(trial.lengthMax, 1e-4);
  EXPECT_LT(trial.momentArmMax, 9e-4);
  EXPECT_LT(trial.translationalMax, 0.015);
}

TEST(PathSurrogate, GC5WithCouplersMatchesExactPaths) {
  MYOKNEE_REQUIRE_DATA("ps/models/GC5.osim");
  const Fitted f = fit("ps/models/GC5.osim", "ps/ik/PS_ngait_og_ss1_kinematics.mot");
  for (const auto& p : f.surrogates.paths)
    for (auto c : p.coordinates) EXPECT_FALSE(f.model->coordinate(c).dependent) << "dependent coordinate in a surrogate";
  const auto knee = musclesSpanning(f, {"knee_angle_l"});
  EXPECT_EQ(knee.size(), 13u);
  report(f, "GC5 (ps ss1)", knee);
  const auto trial = errorOverTrial(f, knee);
  std::printf("  knee-spanning muscles at all 132 IK frames: length max %.3g mm, moment arm max %.3g mm\n",
              1e3 * trial.lengthMax, 1e3 * trial.momentArmMax);
  MYOKNEE_FIGURE("trial_length_max_mm", 1e3 * trial.lengthMax);
  MYOKNEE_FIGURE("trial_moment_arm_max_mm", 1e3 * trial.momentArmMax);
  // Achieved: held-out length RMS 0.034 mm, moment arm RMS 0.20 mm; at the trial's frames length
  // 0.12 mm, moment arm 0.95 mm.
  const auto w = worstOf(f, knee);
  EXPECT_LT(w.lengthRms, 7e-5);
  EXPECT_LT(w.momentArmRms, 4e-4);
  EXPECT_LT(trial.lengthMax, 2e-4);
  EXPECT_LT(trial.momentArmMax, 2e-3);
}

TEST(PathSurrogate, MusclesCommandWritesTheFitReport) {
  MYOKNEE_REQUIRE_DATA("ps/models/GC5.osim");
  const auto dir = test::tempDir("muscles-surrogate");
  const auto r = test::runCli(dir, {"muscles", "--model", test::dataPath("ps/models/GC5.osim"), "--coordinates",
                                    test::dataPath("ps/ik/PS_ngait_og_ss3_kinematics.mot"), "--out", (dir / "ma").string(),
                                    "--prefix", "ss3", "--surrogate"});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const std::string csv = test::readText(dir / "ma" / "ss3_PathSurrogate_fit.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 81);  // header + 80 muscles
  EXPECT_NE(csv.find("\nvasint_l,knee_angle_l,"), std::string::npos);
  EXPECT_NE(r.output.find("path surrogates fitted"), std::string::npos);
}
