// Muscle–tendon calibration: the cost of one SA evaluation (one coordinate changed, the caching
// re-simulating only the MTUs it touches) and of a whole calibration, on both routes —
// ps (GC5 .osim, ss1 + ss3, the seed's objective with the contact terms; study/subject_calibration.h)
// and CEINMS's reference calibration (Running1 + FastWalking1, 147 parameters; ceinms_problem.h).
// Skipped when ../shared/data is absent.
#include "myoknee/calibrate/calibration.h"
#include "myoknee/calibrate/ceinms_problem.h"
#include "myoknee/io/ceinms_calibration.h"
#include "myoknee/io/study_file.h"
#include "myoknee/study/subject_calibration.h"

#include "bench_data.h"

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <filesystem>
#include <optional>
#include <random>

namespace {

using namespace myoknee;

std::string data(const std::string& rel) {
  return (myoknee::bench::sharedDataDir() / rel).string();
}

const calibrate::CalibrationProblem* psProblem() {
  static std::optional<calibrate::CalibrationProblem> p;
  if (!p && std::filesystem::exists(data("ps/etibia/PS_ngait_og_ss1_etibia.sto"))) {
    const study::StudySpec s = io::readStudyFile(std::string(MYOKNEE_SOURCE_DIR) + "/examples/study.xml", data(""));
    std::vector<std::string> warnings;
    p = study::makeSubjectCalibrationProblem(s.subjects.at(0), s.variant("emg_assisted_1dof_calibrated"), warnings);
  }
  return p ? &*p : nullptr;
}

const calibrate::CalibrationProblem* ceinmsProblem() {
  static std::optional<calibrate::CalibrationProblem> p;
  const std::string setupFile = data("ceinms/reference-calibration/ceinmsCalibrationSetup.xml");
  if (!p && std::filesystem::exists(setupFile)) {
    const auto setup = io::readCeinmsCalibrationSetup(setupFile);
    const auto settings = io::readCeinmsCalibrationSettings(setup.calibrationFile);
    std::vector<std::string> warnings;
    p = calibrate::makeCeinmsCalibrationProblem(io::readCeinmsSubject(setup.subjectFile), io::readCeinmsExcitationMap(setup.excitationGeneratorFile),
                                                settings.steps.front(), settings.trialFiles, warnings);
  }
  return p ? &*p : nullptr;
}

// One SA-like evaluation: a random coordinate moved within its bounds, then the objective.
void evaluations(benchmark::State& state, const calibrate::CalibrationProblem* p) {
  if (!p) {
    state.SkipWithError("shared data not found");
    return;
  }
  calibrate::CalibrationObjective objective(*p, true);
  Eigen::VectorXd x = calibrate::startCoordinates(*p);
  for (Eigen::Index i = 0; i < x.size(); ++i) x[i] = std::clamp(x[i], p->parameters[i].lower, p->parameters[i].upper);
  objective(x);
  std::mt19937 rng(1);
  std::uniform_int_distribution<Eigen::Index> pick(0, x.size() - 1);
  std::uniform_real_distribution<double> u(0, 1);
  const long before = objective.simulations();
  for (auto _ : state) {
    const Eigen::Index i = pick(rng);
    const auto& q = p->parameters[static_cast<size_t>(i)];
    x[i] = q.lower + u(rng) * (q.upper - q.lower);
    benchmark::DoNotOptimize(objective(x));
  }
  state.counters["evaluations_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["mtu_trial_simulations_per_evaluation"] =
      static_cast<double>(objective.simulations() - before) / static_cast<double>(state.iterations());
  state.counters["parameters"] = static_cast<double>(x.size());
}

// Arg: the threads the evaluation's trials may use (tbb::global_control); real time.
void BM_CalibrationEvaluationPsGc5(benchmark::State& state) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(state.range(0)));
  evaluations(state, psProblem());
}
void BM_CalibrationEvaluationCeinmsReference(benchmark::State& state) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(state.range(0)));
  evaluations(state, ceinmsProblem());
}

// A whole calibration of ps (the SA with CEINMS's settings; the problem built once, outside); Arg: threads.
void BM_CalibrationWholePsGc5(benchmark::State& state) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(state.range(0)));
  const calibrate::CalibrationProblem* p = psProblem();
  if (!p) {
    state.SkipWithError("shared data not found");
    return;
  }
  long evals = 0;
  for (auto _ : state) evals = calibrate::calibrate(*p, calibrate::SimulatedAnnealingSettings{}).sa.evaluations;
  state.counters["evaluations"] = static_cast<double>(evals);
}

// The ps problem from the files: trial stage, hybrid synthesis and contact maps of ss1 + ss3.
void BM_CalibrationProblemPsGc5(benchmark::State& state) {
  if (!psProblem()) {
    state.SkipWithError("shared data not found");
    return;
  }
  const study::StudySpec s = io::readStudyFile(std::string(MYOKNEE_SOURCE_DIR) + "/examples/study.xml", data(""));
  for (auto _ : state) {
    std::vector<std::string> warnings;
    benchmark::DoNotOptimize(study::makeSubjectCalibrationProblem(s.subjects.at(0), s.variant("emg_assisted_1dof_calibrated"), warnings));
  }
}

}  // namespace

BENCHMARK(BM_CalibrationEvaluationPsGc5)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_CalibrationEvaluationCeinmsReference)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_CalibrationProblemPsGc5)->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK(BM_CalibrationWholePsGc5)->Arg(1)->Arg(2)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
BENCHMARK_MAIN();
