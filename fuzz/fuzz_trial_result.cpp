// Fuzz target: study::readTrialResult (a committed result folder's run.txt, read back by
// `myoknee study --resume` and `--merge`). The bytes are run.txt; scores.csv beside it is a fixed
// valid table (its reader has its own target, fuzz_score_table).
#include "fuzz_input.h"
#include "myoknee/study/trial_run.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const bool scores = [] {
    std::ofstream out(myoknee::fuzz::scratchDir() / "scores.csv", std::ios::binary | std::ios::trunc);
    out << "subject,trial,variant,quantity,item,window,metric,value\nps,ss1,so_1dof,contact_force,total,whole,rmse_bw,0.31\n";
    return true;
  }();
  (void)scores;
  return myoknee::fuzz::fuzzFile(data, size, "run.txt", [](const std::string&) {
    (void)myoknee::study::readTrialResult(myoknee::fuzz::scratchDir().string());
  });
}
