// Fuzz target: io::readCeinmsCalibrationSetup (CEINMScalibrate's setup .xml: subject, excitation
// generator, calibration and output files).
#include "fuzz_input.h"
#include "myoknee/io/ceinms_calibration.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return myoknee::fuzz::fuzzFile(data, size, "input.xml",
                                 [](const std::string& path) { (void)myoknee::io::readCeinmsCalibrationSetup(path); });
}
