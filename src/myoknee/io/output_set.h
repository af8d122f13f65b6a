// All-or-nothing output sets: every file a command writes is staged under a temporary name and
// the whole set is renamed into place at the end, or nothing is.
#pragma once

#include <set>
#include <string>
#include <vector>

namespace myoknee::io {

/// The files of one run. Use:
///   OutputSet out(overwrite);
///   out.folder(dir);              // a folder the run may create (its --out folder), optional
///   out.add(path) for each file;  // before computing: checks and cleans, throws InputError
///   ... compute ...
///   writeSto(table, out.stage(path));   // the writers write to the staged (temporary) name
///   out.commit();                 // every staged file renamed into place
///
/// add() refuses an existing file without `overwrite`, needs the file's folder to exist (or to lie
/// in a declared folder whose nearest existing ancestor is a writable folder) and checks that the
/// folder is writable by creating and removing a probe file, so an unwritable location fails
/// before any computing. It also removes stale temporaries of this output ("<path>.tmp-<pid>…")
/// and staging folders ".myoknee-tmp-<pid>" left by a process that no longer runs, and finishes the commit of a killed run (see below).
///
/// stage() creates missing declared folders and returns "<folder>/.myoknee-tmp-<pid>/<file name>"
/// (same folder, so the final rename is atomic; same file name, so writers that record it, e.g. a
/// .trc header, write the final one). If the set is destroyed without commit() (an exception, a
/// write failure), the staging folders are removed, and so is every folder the set created (when
/// empty): nothing of the run is left.
///
/// commit() first checks that every added file was staged, then writes a journal
/// ".myoknee-commit-<pid>" (staged → final names) beside the first file, renames every file,
/// and removes the journal. A run killed between the journal and its removal leaves complete
/// staged files; the next run that adds an output in that folder finishes the renames (the set
/// is then whole), so a reader never sees a mix of old and new files after recovery.
class OutputSet {
 public:
  explicit OutputSet(bool overwrite) : overwrite_(overwrite) {}
  ~OutputSet();
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;

  /// A folder the run may create (with its parents). Checked for a writable existing ancestor.
  void folder(const std::string& dir);
  /// Registers and checks one output file. Throws InputError.
  void add(const std::string& path);
  /// Takes back an added file the run turned out to have nothing for (it is not written).
  void skip(const std::string& path);
  /// The temporary name to write `path` (added before) to; creates its declared folders.
  std::string stage(const std::string& path);
  /// Renames every staged file into place. Throws InputError naming a file that was added but
  /// not written, or a rename that failed.
  void commit();

  const std::vector<std::string>& files() const { return files_; }

 private:
  bool overwrite_;
  bool committed_ = false;
  std::vector<std::string> folders_, files_;
  std::set<std::string> staged_, probed_;
  std::vector<std::string> createdFolders_, stagingFolders_;
  std::string journal_;
};

/// Removes "<path>.tmp-<pid>…" files and ".myoknee-tmp-<pid>" staging folders beside `path` whose
/// process is gone, and completes the
/// journals ".myoknee-commit-<pid>" of dead processes in the same folder. Used by OutputSet::add
/// and by single-file outputs (checkOutputPath in the tool).
void cleanStaleTemporaries(const std::string& path);

/// Throws InputError unless `dir` (or, when it does not exist, its nearest existing ancestor) is a
/// folder a file can be created in (tested with a probe file). `what` names the output in the message.
void requireWritableFolder(const std::string& dir, const std::string& what);

}  // namespace myoknee::io
