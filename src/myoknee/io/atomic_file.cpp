#include "myoknee/io/atomic_file.h"

#include "myoknee/error.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <vector>
#include <filesystem>
#include <unistd.h>

namespace myoknee::io {

namespace {
/// `name` without a trailing ".tmp-<digits>", or empty when it has none.
std::string withoutTmpSuffix(const std::string& name) {
  const auto at = name.rfind(".tmp-");
  if (at == std::string::npos || at + 5 == name.size()) return {};
  for (std::size_t i = at + 5; i < name.size(); ++i)
    if (name[i] < '0' || name[i] > '9') return {};
  return name.substr(0, at);
}

/// ": <the system's reason>" from errno, or "" when it is not set.
std::string reason() { return errno ? std::string(": ") + std::strerror(errno) : std::string(); }
}  // namespace

std::string finalName(const std::string& path) {
  const std::filesystem::path p(path);
  const std::string parent = p.parent_path().filename().string();
  if (parent.rfind(".myoknee-tmp-", 0) == 0) return (p.parent_path().parent_path() / p.filename()).string();
  if (const std::string folder = withoutTmpSuffix(parent); !folder.empty())
    return (p.parent_path().parent_path() / folder / p.filename()).string();
  if (const std::string file = withoutTmpSuffix(p.filename().string()); !file.empty()) return (p.parent_path() / file).string();
  return path;
}

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  tmp_ = path_ + ".tmp-" + std::to_string(::getpid());
  errno = 0;
  out_.open(tmp_, std::ios::out | std::ios::trunc);
  if (!out_) throw InputError(inputMessage(finalName(path_), "", "cannot open for writing" + reason()));
  out_.precision(17);
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    out_.close();
    std::error_code ec;
    std::filesystem::remove(tmp_, ec);
  }
}

void AtomicFile::commit() {
  const bool failedBefore = !out_;  // an earlier write failed; errno may no longer say why
  errno = 0;
  out_.flush();
  out_.close();
  if (!out_)
    throw InputError(inputMessage(finalName(path_), "", "write failed" + (!failedBefore && errno ? reason() : std::string(" (disk full, a file size limit, or the file cannot be written)"))));
  std::error_code ec;
  std::filesystem::rename(tmp_, path_, ec);
  if (ec) throw InputError(inputMessage(finalName(path_), "", "cannot rename temporary file: " + ec.message()));
  committed_ = true;
}

void writeFolderAtomically(const std::string& folder, const std::function<void(const std::filesystem::path& tmp)>& write) {
  namespace fs = std::filesystem;
  const fs::path final(folder);
  const fs::path tmp = final.string() + ".tmp-" + std::to_string(::getpid());
  std::error_code ec;
  fs::remove_all(tmp, ec);
  // The parents this call creates, innermost first: removed again (when empty) if the write fails,
  // so a failed run (a full disk) leaves no empty folders behind.
  std::vector<fs::path> created;
  for (fs::path p = final.parent_path(); !p.empty() && !fs::exists(p, ec); p = p.parent_path()) {
    created.push_back(p);
    if (p.parent_path() == p) break;
  }
  try {
    fs::create_directories(tmp);
    write(tmp);
    fs::remove_all(final, ec);
    fs::rename(tmp, final);
  } catch (...) {
    fs::remove_all(tmp, ec);
    for (const fs::path& p : created)
      if (fs::is_empty(p, ec)) fs::remove(p, ec);
    throw;
  }
}

}  // namespace myoknee::io
