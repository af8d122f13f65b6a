// Fuzz target: io::readC3d (C3D header, parameters, points, analog).
#include "fuzz_input.h"
#include "myoknee/io/c3d.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return myoknee::fuzz::fuzzFile(data, size, "input.c3d", [](const std::string& path) { (void)myoknee::io::readC3d(path); });
}
