// The study of examples/study.xml (ps: SO, EMG-assisted and calibrated EMG-assisted 1-DoF on five
// trials; dm-bouncy: COMAK and EMG-assisted COMAK): the wall time of each run (trial × variant,
// one at a time) and of the whole study on the machine's cores (runStudy, subjects calibrated first).
// Skipped when ../shared/data is absent.
#include "myoknee/io/study_file.h"
#include "myoknee/study/study_runner.h"
#include "myoknee/study/subject_calibration.h"
#include "myoknee/study/trial_run.h"

#include "bench_data.h"

#include <benchmark/benchmark.h>

#include <filesystem>
#include <map>
#include <optional>
#include <unistd.h>

namespace {

using namespace myoknee;
namespace fs = std::filesystem;

std::string data(const std::string& rel) { return (myoknee::bench::sharedDataDir() / rel).string(); }

const study::StudySpec* exampleStudy() {
  static std::optional<study::StudySpec> s;
  if (!s && fs::exists(data("ps/etibia/PS_ngait_og_ss1_etibia.sto")))
    s = io::readStudyFile(std::string(MYOKNEE_SOURCE_DIR) + "/examples/study.xml", data(""));
  return s ? &*s : nullptr;
}

// The calibrated muscles of a subject, calibrated once (the calibrated runs take them).
const io::CeinmsSubject& calibrated(const study::StudySpec& s, const study::SubjectSpec& subject) {
  static std::map<std::string, io::CeinmsSubject> cache;
  auto it = cache.find(subject.name);
  if (it == cache.end()) {
    const study::VariantSpec* v = nullptr;
    for (const auto& name : subject.variants)
      if (s.variant(name).calibrated) v = &s.variant(name);
    it = cache.emplace(subject.name, study::calibrateSubject(subject, *v, {}).calibrated).first;
  }
  return it->second;
}

void BM_StudyRun(benchmark::State& state, size_t subject, size_t trial, std::string variant) {
  const study::StudySpec* s = exampleStudy();
  const study::SubjectSpec& sub = s->subjects[subject];
  const study::VariantSpec& v = s->variant(variant);
  const auto* cal = v.calibrated ? &calibrated(*s, sub) : nullptr;
  int frames = 0;
  for (auto _ : state) frames = study::runTrialVariant(sub, sub.trials[trial], v, cal).frames;
  state.counters["frames"] = frames;
}

void BM_StudyWhole(benchmark::State& state) {
  const study::StudySpec* s = exampleStudy();
  const fs::path out = fs::temp_directory_path() / ("myoknee-bench-study-" + std::to_string(::getpid()));
  study::StudySummary sum;
  for (auto _ : state) {
    fs::remove_all(out);
    study::StudyRunOptions o;
    o.out = out.string();
    sum = study::runStudy(*s, o);
  }
  fs::remove_all(out);
  state.counters["runs"] = sum.runs;
  state.counters["not_ok"] = sum.runs - sum.ok;
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (const study::StudySpec* s = exampleStudy()) {
    for (const auto& t : study::studyTasks(*s, "out"))
      benchmark::RegisterBenchmark(("BM_StudyRun/" + s->subjects[t.subject].name + "/" + s->subjects[t.subject].trials[t.trial].name + "/" + t.variant).c_str(),
                                   BM_StudyRun, t.subject, t.trial, t.variant)
          ->Unit(benchmark::kSecond)
          ->Iterations(1)
          ->UseRealTime();
    benchmark::RegisterBenchmark("BM_StudyWhole", BM_StudyWhole)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
  } else {
    std::fprintf(stderr, "bench_study: shared data not found; nothing to run\n");
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
