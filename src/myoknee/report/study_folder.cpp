#include "myoknee/report/study_folder.h"

#include "myoknee/error.h"
#include "myoknee/io/score_table.h"

#include <algorithm>
#include <filesystem>
#include <functional>

namespace myoknee::report {

namespace fs = std::filesystem;

namespace {

/// Whether `p` (a file or folder of the study folder, or a symbolic link there) resolves to a
/// place inside the study folder `root` (canonical). A link out of the folder is never followed:
/// the report is shared, and must hold only the study's own files.
bool inside(const fs::path& root, const fs::path& p) {
  std::error_code ec;
  const fs::path c = fs::weakly_canonical(p, ec);
  if (ec) return false;
  const auto r = std::mismatch(root.begin(), root.end(), c.begin(), c.end());
  return r.first == root.end();
}

/// The entries of folder `p` that are folders (`folders`) or regular files named as `wanted` says,
/// inside `root`, in name order; a wanted one that links out of the study folder is left out and
/// noted. Files the report does not read are not looked at at all.
std::vector<fs::path> entries(const fs::path& root, const fs::path& p, bool folders, std::vector<std::string>& notes,
                              const std::function<bool(const std::string&)>& wanted = {}) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(p, ec)) {
    if (folders ? !e.is_directory(ec) : !e.is_regular_file(ec)) continue;
    if (wanted && !wanted(e.path().filename().string())) continue;
    if (e.is_symlink(ec) && !inside(root, e.path())) {
      notes.push_back(e.path().string() + ": a symbolic link out of the study folder, not followed");
      continue;
    }
    out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

StudyFiles findStudyFiles(const std::string& folder) {
  const fs::path given(folder);
  if (!fs::is_directory(given)) throw InputError(inputMessage(folder, "", "a study output folder (it does not exist or is not a folder)"));
  const fs::path root = fs::canonical(given);
  StudyFiles f;
  f.folder = folder;
  f.scores = (given / "scores.csv").string();
  if (!fs::exists(f.scores)) throw InputError(inputMessage(folder, "", "a study output folder holding scores.csv (not found)"));
  if (!inside(root, f.scores)) throw InputError(inputMessage(f.scores, "", "a file of the study folder (it is a symbolic link out of it)"));
  // The settings are the ones the study wrote (study/study_runner.h: its copy of the study file).
  for (const fs::path& e : entries(root, given, false, f.notes, [](const std::string& n) { return n == "study.xml"; })) f.settings.push_back(e.string());
  for (const fs::path& subject : entries(root, given, true, f.notes))
    for (const fs::path& trial : entries(root, subject, true, f.notes))
      for (const fs::path& variant : entries(root, trial, true, f.notes)) {
        const RunId run{subject.filename().string(), trial.filename().string(), variant.filename().string()};
        const auto read = [](const std::string& n) {
          if (n == "convergence.sto" || n == "cycle_kinematics.sto") return true;
          for (const std::string& q : io::scoreQuantities())
            if (n == q + "_estimate.sto" || n == q + "_reference.sto") return true;
          return false;
        };
        const std::vector<fs::path> files = entries(root, variant, false, f.notes, read);
        auto has = [&](const std::string& name) { return std::find(files.begin(), files.end(), variant / name) != files.end(); };
        for (const std::string& q : io::scoreQuantities()) {
          const std::string est = q + "_estimate.sto", ref = q + "_reference.sto";
          if (has(est)) f.series.push_back({run, q, (variant / est).string(), has(ref) ? (variant / ref).string() : ""});
        }
        if (has("convergence.sto")) f.convergence.push_back({run, (variant / "convergence.sto").string()});
        if (has("cycle_kinematics.sto")) f.cycleKinematics.push_back({run, (variant / "cycle_kinematics.sto").string()});
      }
  return f;
}

}  // namespace myoknee::report
