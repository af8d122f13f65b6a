// Fuzz target: io::readCeinmsTable (CEINMS text data files).
#include "fuzz_input.h"
#include "myoknee/io/ceinms.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return myoknee::fuzz::fuzzFile(data, size, "input.csv", [](const std::string& path) { (void)myoknee::io::readCeinmsTable(path); });
}
