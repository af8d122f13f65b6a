// Fuzz target: CEINMS's run files (io/ceinms_calibration.h): the same bytes read as a calibration
// XML, an execution XML, an execution setup and a trial's inputData; each reader must answer bad
// bytes with InputError.
#include "fuzz_input.h"
#include "myoknee/io/ceinms_calibration.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return myoknee::fuzz::fuzzFile(data, size, "input.xml", [](const std::string& path) {
    using namespace myoknee;
    const auto attempt = [&](void (*read)(const std::string&)) {
      try {
        read(path);
      } catch (const InputError&) {
      }
    };
    attempt([](const std::string& p) { (void)io::readCeinmsCalibrationSettings(p); });
    attempt([](const std::string& p) { (void)io::readCeinmsExecution(p); });
    attempt([](const std::string& p) { (void)io::readCeinmsExecutionSetup(p); });
    attempt([](const std::string& p) { (void)io::readCeinmsInputData(p); });
  });
}
