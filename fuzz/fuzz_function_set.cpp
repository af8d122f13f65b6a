// Fuzz target: io::readFunctionSet (OpenSim FunctionSet .xml).
#include "fuzz_input.h"
#include "myoknee/io/function_set.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return myoknee::fuzz::fuzzFile(data, size, "input.xml", [](const std::string& path) { (void)myoknee::io::readFunctionSet(path); });
}
