#include "myoknee/io/atomic_file.h"

#include "myoknee/error.h"

#include <cstdio>
#include <filesystem>
#include <unistd.h>

namespace myoknee::io {

namespace {
/// The name to show for `path`: a file staged by an OutputSet (".../.myoknee-tmp-<pid>/name") is
/// reported under its final name.
std::string shownName(const std::string& path) {
  const std::filesystem::path p(path);
  if (p.parent_path().filename().string().rfind(".myoknee-tmp-", 0) == 0)
    return (p.parent_path().parent_path() / p.filename()).string();
  return path;
}
}  // namespace

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  tmp_ = path_ + ".tmp-" + std::to_string(::getpid());
  out_.open(tmp_, std::ios::out | std::ios::trunc);
  if (!out_) throw InputError(inputMessage(shownName(path_), "", "cannot open for writing"));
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
  out_.flush();
  out_.close();
  if (!out_) throw InputError(inputMessage(shownName(path_), "", "write failed (disk full or the file cannot be written)"));
  std::error_code ec;
  std::filesystem::rename(tmp_, path_, ec);
  if (ec) throw InputError(inputMessage(shownName(path_), "", "cannot rename temporary file: " + ec.message()));
  committed_ = true;
}

void writeFolderAtomically(const std::string& folder, const std::function<void(const std::filesystem::path& tmp)>& write) {
  namespace fs = std::filesystem;
  const fs::path final(folder);
  const fs::path tmp = final.string() + ".tmp-" + std::to_string(::getpid());
  std::error_code ec;
  fs::remove_all(tmp, ec);
  fs::create_directories(tmp);
  try {
    write(tmp);
    fs::remove_all(final, ec);
    fs::rename(tmp, final);
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
}

}  // namespace myoknee::io
