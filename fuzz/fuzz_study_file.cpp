// Fuzz target: io::readStudyFile (study .xml). Its relative paths are resolved against the shared
// data (MYOKNEE_DATA, else ../shared/data as fuzz/run uses), so a mutated seed still names files that
// exist and the reader goes past its path checks into the variants, subjects, trials and their
// comak_settings files.
#include "fuzz_input.h"
#include "myoknee/io/study_file.h"

#include <cstdlib>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string root = [] {
    const char* d = std::getenv("MYOKNEE_DATA");
    return std::string(d && *d ? d : "../shared/data");
  }();
  return myoknee::fuzz::fuzzFile(data, size, "input.xml", [](const std::string& path) { (void)myoknee::io::readStudyFile(path, root); });
}
