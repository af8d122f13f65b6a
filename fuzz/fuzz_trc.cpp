// Fuzz target: io::readTrc (.trc marker files).
#include "fuzz_input.h"
#include "myoknee/io/trc.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return myoknee::fuzz::fuzzFile(data, size, "input.trc", [](const std::string& path) { (void)myoknee::io::readTrc(path); });
}
