// Muscle paths per frame: lengths, speeds and moment arms of all 44 muscles of P1_lenhart2015
// (31 ellipsoid and 8 cylinder wraps), exact and by polynomial surrogates, at frames of the dm-bouncy IK (skipped without ../shared/data).
#include "myoknee/io/osim.h"
#include "myoknee/io/table.h"
#include "myoknee/mechanics/kinematics.h"
#include "myoknee/muscle/path.h"
#include "myoknee/muscle/path_surrogate.h"
#include "myoknee/muscle/path_trial.h"

#include "bench_data.h"

#include <benchmark/benchmark.h>

#include <filesystem>

namespace {

std::string data(const std::string& rel) {
  return (myoknee::bench::sharedDataDir() / rel).string();
}

struct Lenhart {
  std::unique_ptr<const myoknee::model::Model> model;
  Eigen::MatrixXd Q;
};

bool load(Lenhart& l, benchmark::State& state) {
  using namespace myoknee;
  const std::string osim = data("dm-bouncy/model/P1_lenhart2015.osim");
  if (!std::filesystem::exists(osim)) {
    state.SkipWithError("shared data not found");
    return false;
  }
  l.model = model::compile(io::readOsim(osim), model::CompileOptions::withoutContact());
  l.Q = mechanics::coordinatesFromTable(*l.model, io::readSto(data("dm-bouncy/trial/DM_bouncy1_1_IK.mot")));
  return true;
}

/// One frame: kinematics, then length, speed and moment arms (all coordinates) of every muscle.
void BM_MusclePathsFrameLenhart2015(benchmark::State& state) {
  using namespace myoknee;
  Lenhart l;
  if (!load(l, state)) return;
  model::Data d(*l.model);
  Eigen::VectorXd r(l.model->numCoordinates());
  Eigen::Index row = 0;
  for (auto _ : state) {
    d.q = l.Q.row(row).transpose();
    d.qdot.setConstant(0.1);
    mechanics::applyCouplers(*l.model, d.q);
    mechanics::calcVelocityKinematics(*l.model, d);
    for (const auto& m : l.model->muscles()) {
      muscle::calcPathState(*l.model, d, m.path, true, d.pathState);
      muscle::calcMomentArms(*l.model, d, m.path, d.pathState, r);
      benchmark::DoNotOptimize(r.data());
    }
    row = (row + 7) % l.Q.rows();
  }
  state.counters["muscles"] = static_cast<double>(l.model->muscles().size());
}
BENCHMARK(BM_MusclePathsFrameLenhart2015)->Unit(benchmark::kMicrosecond);

/// The batch form over the whole trial (frames × muscles), per frame.
void BM_MusclePathTrialLenhart2015(benchmark::State& state) {
  using namespace myoknee;
  Lenhart l;
  if (!load(l, state)) return;
  model::Data d(*l.model);
  const Eigen::MatrixXd Qdot = Eigen::MatrixXd::Constant(l.Q.rows(), l.Q.cols(), 0.1);
  for (auto _ : state) {
    auto t = muscle::calcMusclePathTrial(*l.model, d, l.Q, Qdot);
    benchmark::DoNotOptimize(t.length.data());
  }
  state.counters["frames"] = static_cast<double>(l.Q.rows());
  state.SetItemsProcessed(state.iterations() * l.Q.rows());
}
BENCHMARK(BM_MusclePathTrialLenhart2015)->Unit(benchmark::kMillisecond);

/// One frame with the polynomial surrogates (fitted once around the trial): length and moment arms
/// of every muscle, no kinematics needed.
void BM_MusclePathSurrogatesFrameLenhart2015(benchmark::State& state) {
  using namespace myoknee;
  Lenhart l;
  if (!load(l, state)) return;
  model::Data d(*l.model);
  const muscle::MusclePathSurrogates s = muscle::fitMusclePathSurrogates(*l.model, d, l.Q);
  muscle::SurrogateWorkspace work;
  work.reserve(s);
  Eigen::VectorXd r(l.model->numCoordinates());
  Eigen::Index row = 0;
  int terms = 0;
  for (const auto& p : s.paths) terms += p.numTerms();
  Eigen::VectorXd q(l.model->numCoordinates());
  for (auto _ : state) {
    q = l.Q.row(row).transpose();
    for (const auto& p : s.paths) {
      auto ma = r.head(static_cast<Eigen::Index>(p.coordinates.size()));
      benchmark::DoNotOptimize(muscle::calcSurrogateLength(p, q, work, ma));
    }
    row = (row + 7) % l.Q.rows();
  }
  state.counters["terms"] = terms;
}
BENCHMARK(BM_MusclePathSurrogatesFrameLenhart2015)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
