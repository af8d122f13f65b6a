#include "myoknee/io/output_set.h"

#include "myoknee/error.h"

#include <cerrno>
#include <csignal>
#include <fstream>
#include <filesystem>
#include <unistd.h>

namespace myoknee::io {

namespace fs = std::filesystem;

namespace {

const std::string kJournalPrefix = ".myoknee-commit-";
const char* const kWrittenMeanwhile = "was written by another run while this one computed; nothing of this run was written "
                                      "(pass --overwrite to replace it, or choose another output)";
const std::string kStagingPrefix = ".myoknee-tmp-";

fs::path stagingFolder(const fs::path& finalFile) {
  const fs::path p = finalFile.parent_path();
  return (p.empty() ? fs::path(".") : p) / (kStagingPrefix + std::to_string(::getpid()));
}

/// True when no process `pid` exists (kill(pid, 0) fails with ESRCH).
bool processGone(long pid) { return pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH; }

/// The pid in "<prefix><digits>…", or -1.
long pidAfter(const std::string& name, const std::string& prefix) {
  if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) return -1;
  long pid = 0;
  size_t i = prefix.size();
  for (; i < name.size() && name[i] >= '0' && name[i] <= '9'; ++i) {
    if (pid > 100000000) return -1;  // no such pid (and no overflow)
    pid = pid * 10 + (name[i] - '0');
  }
  return i == prefix.size() ? -1 : pid;
}

void finishJournal(const fs::path& journal) {
  std::ifstream in(journal);
  std::string line;
  while (std::getline(in, line)) {
    const auto tab = line.find('\t');
    if (tab == std::string::npos) continue;
    std::error_code ec;
    const fs::path staged = line.substr(0, tab), final = line.substr(tab + 1);
    if (fs::exists(staged, ec)) fs::rename(staged, final, ec);
  }
  in.close();
  std::error_code ec;
  fs::remove(journal, ec);
}

fs::path folderOf(const std::string& path) {
  const fs::path p = fs::path(path).parent_path();
  return p.empty() ? fs::path(".") : p;
}

}  // namespace

void cleanStaleTemporaries(const std::string& path) {
  const fs::path dir = folderOf(path);
  const std::string prefix = fs::path(path).filename().string() + ".tmp-";
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;
  std::vector<fs::path> journals, stale, staging;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (processGone(pidAfter(name, kJournalPrefix))) journals.push_back(it->path());
    else if (processGone(pidAfter(name, kStagingPrefix))) staging.push_back(it->path());
    else if (processGone(pidAfter(name, prefix))) stale.push_back(it->path());
  }
  for (const auto& j : journals) finishJournal(j);  // first: it moves complete staged files into place
  for (const auto& s : staging) fs::remove_all(s, ec);
  for (const auto& s : stale) fs::remove(s, ec);
}

void requireWritableFolder(const std::string& dir, const std::string& what) {
  fs::path p = dir.empty() ? fs::path(".") : fs::path(dir);
  std::error_code ec;
  while (!fs::exists(p, ec)) {
    const fs::path parent = p.parent_path();
    if (parent.empty() || parent == p) {
      p = ".";
      break;
    }
    p = parent;
  }
  if (!fs::is_directory(p, ec))
    throw InputError(inputMessage(what, "", p.string() + " is not a folder, so the output cannot be written there"));
  const fs::path probe = p / (".myoknee-probe-" + std::to_string(::getpid()));
  {
    std::ofstream f(probe);
    if (!f) throw InputError(inputMessage(what, "", "folder " + p.string() + " is not writable"));
  }
  fs::remove(probe, ec);
}

OutputSet::~OutputSet() {
  std::error_code ec;
  for (const auto& d : stagingFolders_) fs::remove_all(d, ec);
  if (committed_) return;
  if (!journal_.empty()) fs::remove(journal_, ec);
  for (auto it = createdFolders_.rbegin(); it != createdFolders_.rend(); ++it)
    if (fs::is_empty(*it, ec)) fs::remove(*it, ec);
}

void OutputSet::folder(const std::string& dir) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw InputError(inputMessage(dir, "", "the output folder is a file"));
  requireWritableFolder(dir, dir);
  fs::path norm = fs::path(dir).lexically_normal();
  if (norm.filename().empty() && norm.has_parent_path()) norm = norm.parent_path();  // "out/" is "out"
  folders_.push_back(norm.string());
}

void OutputSet::add(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError(inputMessage(path, "", "output is a folder, expected a file name"));
  cleanStaleTemporaries(path);
  if (!overwrite_ && fs::exists(path, ec))
    throw InputError(inputMessage(path, "", "output exists; pass --overwrite to replace it"));
  const fs::path parent = folderOf(path);
  if (!fs::exists(parent, ec)) {
    const std::string norm = parent.lexically_normal().string();
    bool declared = false;
    for (const auto& d : folders_)
      if (norm == d || norm.compare(0, d.size() + 1, d + "/") == 0) declared = true;
    if (!declared) throw InputError(inputMessage(path, "", "output folder " + parent.string() + " does not exist"));
  }
  if (probed_.insert(parent.lexically_normal().string()).second) requireWritableFolder(parent.string(), path);
  files_.push_back(path);
}

void OutputSet::skip(const std::string& path) {
  for (auto it = files_.begin(); it != files_.end(); ++it)
    if (*it == path) {
      files_.erase(it);
      return;
    }
}

std::string OutputSet::stage(const std::string& path) {
  bool known = false;
  for (const auto& f : files_) known = known || f == path;
  if (!known) throw std::logic_error("OutputSet::stage: " + path + " was not added");
  // Create the missing folders, outermost first, remembering them for the clean-up.
  std::vector<fs::path> missing;
  std::error_code ec;
  for (fs::path p = folderOf(path); !fs::exists(p, ec); p = p.parent_path()) {
    missing.push_back(p);
    if (p.parent_path().empty() || p.parent_path() == p) break;
  }
  for (auto it = missing.rbegin(); it != missing.rend(); ++it) {
    if (!fs::create_directory(*it, ec) && ec)
      throw InputError(inputMessage(path, "", "cannot create folder " + it->string() + ": " + ec.message()));
    createdFolders_.push_back(it->string());
  }
  const fs::path staging = stagingFolder(path);
  if (!fs::exists(staging, ec)) {
    if (!fs::create_directory(staging, ec) && ec)
      throw InputError(inputMessage(path, "", "cannot create the staging folder " + staging.string() + ": " + ec.message()));
    stagingFolders_.push_back(staging.string());
  }
  staged_.insert(path);
  return (staging / fs::path(path).filename()).string();
}

void OutputSet::commit() {
  auto stagedName = [](const std::string& f) { return (stagingFolder(f) / fs::path(f).filename()).string(); };
  for (const auto& f : files_) {
    std::error_code ec;
    if (!staged_.count(f) || !fs::exists(stagedName(f), ec))
      throw InputError(inputMessage(f, "", "was not written (internal: an output of the set is missing)"));
  }
  if (!files_.empty()) {
    const fs::path journal = folderOf(files_.front()) / (kJournalPrefix + std::to_string(::getpid()));
    if (files_.size() > 1) {
      journal_ = journal.string();
      std::ofstream j(journal);
      for (const auto& f : files_) j << stagedName(f) << '\t' << f << '\n';
      j.close();
      if (!j) throw InputError(inputMessage(journal.string(), "", "cannot write the commit journal"));
    }
    // Without --overwrite nothing is replaced, not even a file another run wrote while this one
    // computed (two runs into one folder): all are checked, then each is linked into place, which
    // fails rather than replace.
    if (!overwrite_)
      for (const auto& f : files_)
        if (std::error_code ec; fs::exists(f, ec)) throw InputError(inputMessage(f, "", kWrittenMeanwhile));
    for (const auto& f : files_) {
      std::error_code ec;
      if (!overwrite_) {
        if (::link(stagedName(f).c_str(), f.c_str()) == 0) {
          fs::remove(stagedName(f), ec);
          continue;
        }
        if (errno == EEXIST) throw InputError(inputMessage(f, "", kWrittenMeanwhile));
      }
      fs::rename(stagedName(f), f, ec);  // --overwrite, or a file system without hard links
      if (ec) throw InputError(inputMessage(f, "", "cannot rename the staged file into place: " + ec.message()));
    }
    std::error_code ec;
    fs::remove(journal, ec);
  }
  std::error_code ec;
  for (const auto& d : stagingFolders_) fs::remove_all(d, ec);
  stagingFolders_.clear();
  committed_ = true;
}

}  // namespace myoknee::io
