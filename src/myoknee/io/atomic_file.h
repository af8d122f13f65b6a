// Writing output files safely: to a temporary name, renamed into place on commit().
#pragma once

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

namespace myoknee::io {

/// The name to show the user for `path`, an output being written: a file staged by an OutputSet
/// (".../.myoknee-tmp-<pid>/name"), a file of a folder written atomically ("<folder>.tmp-<pid>/name")
/// or an AtomicFile's temporary ("<path>.tmp-<pid>") is named by the final path it is written to,
/// never by the hidden temporary the user has never seen.
std::string finalName(const std::string& path);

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

/// A folder written as a unit: `write` fills the temporary sibling "<folder>.tmp-<pid>", which is
/// then renamed to <folder> (an existing <folder> is replaced; missing parents are created). If
/// `write` throws, the temporary folder is removed and the exception passes on.
void writeFolderAtomically(const std::string& folder, const std::function<void(const std::filesystem::path& tmp)>& write);

}  // namespace myoknee::io
