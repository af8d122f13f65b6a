// Fuzz target: io::readScoreTable (a study's scores.csv).
#include "fuzz_input.h"
#include "myoknee/io/score_table.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return myoknee::fuzz::fuzzFile(data, size, "scores.csv", [](const std::string& path) { (void)myoknee::io::readScoreTable(path); });
}
