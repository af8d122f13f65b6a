// Joint reactions per frame on ps GC5 (80 muscles, 15 bodies) with OpenSim 3.3's static-
// optimisation forces (skipped when ../shared/data is absent).
#include "myoknee/io/external_loads.h"
#include "myoknee/io/osim.h"
#include "myoknee/io/table.h"
#include "myoknee/mechanics/external_loads.h"
#include "myoknee/mechanics/joint_reaction.h"
#include "myoknee/mechanics/kinematics.h"

#include "bench_data.h"

#include <benchmark/benchmark.h>

#include <filesystem>
#include <memory>

namespace {

std::string data(const std::string& rel) {
  return (myoknee::bench::sharedDataDir() / rel).string();
}

using namespace myoknee;

/// One frame (ss1, t ≈ 0.2 s, stance): external loads, every muscle's path tension, the tip-to-base
/// balance; range(0) = 0: every joint, 1: the left knee only.
void BM_JointReactionFrameGc5(benchmark::State& state) {
  const std::string osim = data("ps/models/GC5.osim");
  if (!std::filesystem::exists(osim)) {
    state.SkipWithError("shared data not found");
    return;
  }
  const auto model = model::compile(io::readOsim(osim));
  const io::Table q = io::readSto(data("ps/ik/PS_ngait_og_ss1_kinematics.mot"));
  const io::Table forces = io::readSto(data("ps/reference-opensim/PS_ngait_og_ss1_StaticOptimization_force.sto"));
  const mechanics::ExternalLoadSet loads(*model, io::readExternalLoads(data("ps/grf/PS_ngait_og_ss1_External_Forces.xml"),
                                                                       data("ps/grf/PS_ngait_og_ss1_kinetics.mot")));
  const Eigen::MatrixXd Q = mechanics::coordinatesFromTable(*model, q);
  const Eigen::Index row = 24;
  Eigen::VectorXd tension(static_cast<Eigen::Index>(model->muscles().size()));
  for (size_t j = 0; j < model->muscles().size(); ++j)
    tension[static_cast<Eigen::Index>(j)] = forces.data(row, forces.requireColumn(model->muscles()[j].name));
  const mechanics::AppliedActuation actuation{&tension, nullptr};
  const auto joints = mechanics::findReactionJoints(*model, state.range(0) == 0 ? std::vector<std::string>{}
                                                                                 : std::vector<std::string>{"walker_knee_l"}, osim);
  model::Data d(*model);
  mechanics::JointReactionWorkspace ws(*model);
  std::vector<mechanics::JointReaction> out(joints.size());
  std::vector<mechanics::BodyLoad> bodyLoads;
  const double t = q.time[row];
  for (auto _ : state) {
    d.q = Q.row(row).transpose();
    d.qdot.setConstant(0.1);
    d.qddot.setConstant(0.2);
    mechanics::calcPositionKinematics(*model, d);
    bodyLoads.clear();
    loads.calcLoads(*model, d, t, bodyLoads);
    mechanics::calcJointReactions(*model, d, bodyLoads, actuation, {}, joints, mechanics::ReactionFrame::Child, ws, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetLabel(state.range(0) == 0 ? "all joints" : "left knee");
}
}  // namespace

BENCHMARK(BM_JointReactionFrameGc5)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
