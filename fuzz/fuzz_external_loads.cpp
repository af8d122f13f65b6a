// Fuzz target: io::readExternalLoads (ExternalLoads .xml; its data file, if named, is looked up beside it).
#include "fuzz_input.h"
#include "myoknee/io/external_loads.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return myoknee::fuzz::fuzzFile(data, size, "input.xml", [](const std::string& path) { (void)myoknee::io::readExternalLoads(path, std::nullopt); });
}
