// Fuzz target: io::readIKSettings (InverseKinematicsTool setups).
#include "fuzz_input.h"
#include "myoknee/io/ik_settings.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return myoknee::fuzz::fuzzFile(data, size, "input.xml", [](const std::string& path) { (void)myoknee::io::readIKSettings(path); });
}
