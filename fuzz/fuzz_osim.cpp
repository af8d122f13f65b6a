// Fuzz target: io::readOsim (.osim models).
#include "fuzz_input.h"
#include "myoknee/io/osim.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return myoknee::fuzz::fuzzFile(data, size, "input.osim", [](const std::string& path) { (void)myoknee::io::readOsim(path); });
}
