// Fuzz target: io::readMesh on .stl (binary and ASCII).
#include "fuzz_input.h"
#include "myoknee/io/mesh.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return myoknee::fuzz::fuzzFile(data, size, "input.stl", [](const std::string& path) { (void)myoknee::io::readMesh(path); });
}
