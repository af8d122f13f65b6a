#include "myoknee/report/study_folder.h"

#include "myoknee/error.h"
#include "myoknee/io/score_table.h"

#include <algorithm>
#include <filesystem>

namespace myoknee::report {

namespace fs = std::filesystem;

namespace {

std::vector<fs::path> sortedDirectories(const fs::path& p) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(p))
    if (e.is_directory()) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

bool isSettingsFile(const fs::path& p) {
  const std::string ext = p.extension().string();
  return ext == ".xml" || ext == ".toml" || ext == ".txt" || ext == ".json";
}

}  // namespace

StudyFiles findStudyFiles(const std::string& folder) {
  const fs::path root(folder);
  if (!fs::is_directory(root)) throw InputError(inputMessage(folder, "", "a study output folder (it does not exist or is not a folder)"));
  StudyFiles f;
  f.folder = folder;
  f.scores = (root / "scores.csv").string();
  if (!fs::exists(f.scores)) throw InputError(inputMessage(folder, "", "a study output folder holding scores.csv (not found)"));
  for (const auto& e : fs::directory_iterator(root))
    if (e.is_regular_file() && isSettingsFile(e.path())) f.settings.push_back(e.path().string());
  for (const fs::path& subject : sortedDirectories(root))
    for (const fs::path& trial : sortedDirectories(subject))
      for (const fs::path& variant : sortedDirectories(trial)) {
        const RunId run{subject.filename().string(), trial.filename().string(), variant.filename().string()};
        for (const std::string& q : io::scoreQuantities()) {
          const fs::path est = variant / (q + "_estimate.sto"), ref = variant / (q + "_reference.sto");
          if (fs::exists(est)) f.series.push_back({run, q, est.string(), fs::exists(ref) ? ref.string() : ""});
        }
        if (fs::exists(variant / "convergence.sto")) f.convergence.push_back({run, (variant / "convergence.sto").string()});
        for (const auto& e : fs::directory_iterator(variant))
          if (e.is_regular_file() && e.path().stem() == "settings") f.settings.push_back(e.path().string());
      }
  std::sort(f.settings.begin(), f.settings.end());
  return f;
}

}  // namespace myoknee::report
