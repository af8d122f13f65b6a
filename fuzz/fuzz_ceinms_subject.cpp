// Fuzz target: io::readCeinmsSubject (CEINMS subject .xml).
#include "fuzz_input.h"
#include "myoknee/io/ceinms.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return myoknee::fuzz::fuzzFile(data, size, "input.xml", [](const std::string& path) { (void)myoknee::io::readCeinmsSubject(path); });
}
