// Writing output files safely: to a temporary name, renamed into place on commit().
#pragma once

#include <fstream>
#include <string>

namespace myoknee::io {

/// An output file written to "<path>.tmp-<pid>" and renamed to <path> by commit(). If the
/// object is destroyed without commit() (an exception), the temporary file is removed, so no
/// partial output is ever left under the final name.
class AtomicFile {
 public:
  explicit AtomicFile(std::string path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  std::ofstream& stream() { return out_; }
  void commit();

 private:
  std::string path_, tmp_;
  std::ofstream out_;
  bool committed_ = false;
};

}  // namespace myoknee::io
