// Fuzz target: the OpenSim set files read beside a model or a tool's setup: a reserve-actuator
// ForceSet (io::readActuatorForceSet) and a MarkerSet (io::readMarkerSet) into an empty model spec,
// an IKTaskSet (io::readIKTaskSet) and a ScaleSet (io::readScaleSet): the same bytes to each; each
// reader must answer bad bytes with InputError.
#include "fuzz_input.h"
#include "myoknee/io/ik_settings.h"
#include "myoknee/io/osim.h"
#include "myoknee/io/scale_settings.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return myoknee::fuzz::fuzzFile(data, size, "input.xml", [](const std::string& path) {
    using namespace myoknee;
    const auto attempt = [&](void (*read)(const std::string&)) {
      try {
        read(path);
      } catch (const InputError&) {
      }
    };
    attempt([](const std::string& p) {
      model::ModelSpec spec;
      io::readActuatorForceSet(p, spec);
    });
    attempt([](const std::string& p) {
      model::ModelSpec spec;
      io::readMarkerSet(p, spec);
    });
    attempt([](const std::string& p) { (void)io::readIKTaskSet(p); });
    attempt([](const std::string& p) { (void)io::readScaleSet(p); });
  });
}
