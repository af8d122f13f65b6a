#include "myoknee/io/atomic_file.h"

#include "myoknee/error.h"

#include <cstdio>
#include <filesystem>
#include <unistd.h>

namespace myoknee::io {

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  tmp_ = path_ + ".tmp-" + std::to_string(::getpid());
  out_.open(tmp_, std::ios::out | std::ios::trunc);
  if (!out_) throw InputError(inputMessage(path_, "", "cannot open for writing"));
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
  if (!out_) throw InputError(inputMessage(path_, "", "write failed"));
  out_.close();
  std::error_code ec;
  std::filesystem::rename(tmp_, path_, ec);
  if (ec) throw InputError(inputMessage(path_, "", "cannot rename temporary file: " + ec.message()));
  committed_ = true;
}

}  // namespace myoknee::io
