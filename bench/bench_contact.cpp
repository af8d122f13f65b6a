// One contact evaluation of the DM tibiofemoral pair (knee_contact: 15042 casting triangles of
// the tibial insert into the 24960 of the femoral component) at the dm-bouncy IK frame with the
// most contacting triangles: cold (every ray through the BVH), with temporal coherence (the
// previous hit and its neighbours first), and with the 6×6 stiffness (skipped without ../shared/data).
#include "myoknee/io/osim.h"
#include "myoknee/io/table.h"
#include "myoknee/mechanics/kinematics.h"
#include "myoknee/tissue/contact_stage.h"

#include "bench_data.h"

#include <benchmark/benchmark.h>

#include <filesystem>

namespace {

using namespace myoknee;

std::string data(const std::string& rel) {
  return (myoknee::bench::sharedDataDir() / rel).string();
}

struct DM {
  std::unique_ptr<const model::Model> model;
  std::unique_ptr<model::Data> data;
  int pair = 0;
};

/// The DM model at its most loaded IK frame (knee_contact), or nullptr without the data.
DM* loadDM() {
  static DM dm;
  static bool tried = false;
  if (tried) return dm.model ? &dm : nullptr;
  tried = true;
  const std::string osim = data("dm/DM.osim");
  if (!std::filesystem::exists(osim)) return nullptr;
  dm.model = model::compile(io::readOsim(osim));
  dm.data = std::make_unique<model::Data>(*dm.model);
  const Eigen::MatrixXd Q = mechanics::coordinatesFromTable(*dm.model, io::readSto(data("dm-bouncy/trial/DM_bouncy1_1_IK.mot")));
  for (int k = 0; k < static_cast<int>(dm.model->contacts().size()); ++k)
    if (dm.model->contacts()[k].parameters.name == "knee_contact") dm.pair = k;
  Eigen::Index best = 0;
  int most = -1;
  for (Eigen::Index r = 0; r < Q.rows(); ++r) {
    dm.data->q = Q.row(r).transpose();
    mechanics::calcPositionKinematics(*dm.model, *dm.data);
    tissue::calcContactPair(*dm.model, *dm.data, dm.pair);
    if (dm.data->contacts[dm.pair].total.numContacting > most) {
      most = dm.data->contacts[dm.pair].total.numContacting;
      best = r;
    }
  }
  dm.data->q = Q.row(best).transpose();
  mechanics::calcPositionKinematics(*dm.model, *dm.data);
  return &dm;
}

void run(benchmark::State& state, bool coherence, bool stiffness) {
  DM* dm = loadDM();
  if (!dm) {
    state.SkipWithError("shared data not found");
    return;
  }
  tissue::ContactOptions o;
  o.temporalCoherence = coherence;
  o.stiffness = stiffness;
  tissue::calcContactPair(*dm->model, *dm->data, dm->pair, o);  // warms the cache
  for (auto _ : state) {
    tissue::calcContactPair(*dm->model, *dm->data, dm->pair, o);
    benchmark::DoNotOptimize(dm->data->contacts[dm->pair].total.force);
  }
  const auto& s = dm->data->contacts[dm->pair];
  state.counters["casting_triangles"] = static_cast<double>(s.depth.size());
  state.counters["contacting"] = s.total.numContacting;
  state.counters["bvh_queries"] = s.bvhQueries;
  state.counters["force_N"] = s.total.force.norm();
}

void BM_ContactDMTibiofemoralCold(benchmark::State& state) { run(state, false, false); }
void BM_ContactDMTibiofemoralCoherent(benchmark::State& state) { run(state, true, false); }
void BM_ContactDMTibiofemoralCoherentWithStiffness(benchmark::State& state) { run(state, true, true); }

}  // namespace

BENCHMARK(BM_ContactDMTibiofemoralCold)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ContactDMTibiofemoralCoherent)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ContactDMTibiofemoralCoherentWithStiffness)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
