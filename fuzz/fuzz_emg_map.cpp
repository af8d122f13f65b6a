// Fuzz target: io::readEmgMap (EMG channel → muscle .csv).
#include "fuzz_input.h"
#include "myoknee/io/emg_map.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return myoknee::fuzz::fuzzFile(data, size, "input.csv", [](const std::string& path) { (void)myoknee::io::readEmgMap(path); });
}
