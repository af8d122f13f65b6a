// A program built against the installed library (examples/consumer/CMakeLists.txt): the demo
// leg and its synthetic walking trial from libmyoknee, inverse dynamics of the true kinematics,
// written as an OpenSim .sto, and the peak knee moment printed.
#include "myoknee/demo/demo_model.h"
#include "myoknee/error.h"
#include "myoknee/io/table.h"
#include "myoknee/mechanics/external_loads.h"
#include "myoknee/mechanics/trial.h"
#include "myoknee/model/model.h"
#include "myoknee/version.h"

#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: consumer OUT.sto\n");
    return 2;
  }
  try {
    using namespace myoknee;
    model::ModelSpec spec = demo::makeDemoLegSpec();
    demo::addDemoMuscles(spec);
    const auto model = model::compile(spec);
    const demo::DemoTrial trial = demo::makeDemoTrial(*model);
    const mechanics::ExternalLoadSet loads(*model, trial.loads);
    mechanics::TrialSettings settings;
    settings.lowpassCutoff = 6;
    settings.musclePaths = false;
    const io::Table id = mechanics::inverseDynamicsTable(*model, mechanics::prepareTrial(*model, trial.coordinates, &loads, nullptr, settings));
    io::writeSto(id, argv[1]);
    const auto knee = id.data.col(id.requireColumn("knee_angle_r_moment"));
    std::printf("%s: %d frames, peak knee moment %.1f N m, written to %s\n", writtenBy().c_str(), static_cast<int>(id.rows()),
                knee.cwiseAbs().maxCoeff(), argv[1]);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return 1;
  }
}
