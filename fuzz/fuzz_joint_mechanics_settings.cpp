// Fuzz target: io::readJointMechanicsSettings (JointMechanicsTool settings).
#include "fuzz_input.h"
#include "myoknee/io/joint_mechanics_settings.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return myoknee::fuzz::fuzzFile(data, size, "input.xml",
                                 [](const std::string& path) { (void)myoknee::io::readJointMechanicsSettings(path); });
}
