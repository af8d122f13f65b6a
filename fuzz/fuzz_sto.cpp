// Fuzz target: io::readSto (.sto/.mot tables, NaN admitted as for markers).
#include "fuzz_input.h"
#include "myoknee/io/table.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return myoknee::fuzz::fuzzFile(data, size, "input.sto", [](const std::string& path) { (void)myoknee::io::readSto(path, true); });
}
