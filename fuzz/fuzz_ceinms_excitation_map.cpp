// Fuzz target: io::readCeinmsExcitationMap (CEINMS excitation generator .xml, either form).
#include "fuzz_input.h"
#include "myoknee/io/ceinms.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return myoknee::fuzz::fuzzFile(data, size, "input.xml", [](const std::string& path) { (void)myoknee::io::readCeinmsExcitationMap(path); });
}
