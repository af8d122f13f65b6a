// Names from users' files and flags that become file or folder names (a study's subject, trial and
// variant names, a settings file's results_prefix, --prefix, a model's name as the default prefix,
// coordinate and mesh names in output file names): one rule, checked wherever a name becomes a
// path, so that no output lands outside the folder the user gave.
#pragma once

#include <string>
#include <string_view>

namespace myoknee::io {

/// Why `name` cannot be one file or folder name inside an output folder; empty when it can. Refused:
/// an empty name, "." and "..", a path separator ('/' or '\'), an absolute or drive path (':'),
/// a control character (bytes 0x00-0x1f and 0x7f), a character Windows forbids in names (< > " | ? *),
/// leading or trailing white space, a leading '.' (hidden files, and the tool's own staging folders
/// .myoknee-tmp-<pid>), ".tmp-" anywhere (the temporaries of atomic writes "<name>.tmp-<pid>",
/// which the next run removes) and more than 200 bytes (file systems allow 255 for the whole name,
/// and the tool adds suffixes).
std::string pathNameProblem(std::string_view name);

/// Throws InputError "<file>: <where>: <what> '<name>' cannot be a file or folder name: <problem>"
/// when pathNameProblem(name) is not empty. `what` says what the name is ("variant name",
/// "--prefix", "results_prefix"); `file` and `where` may be empty (a flag).
void requirePathName(std::string_view name, const std::string& what, const std::string& file = "", const std::string& where = "");

/// The message requirePathName throws, for readers that add their own file and element
/// (the XML readers' fail()); empty when the name is fine.
std::string pathNameMessage(std::string_view name, const std::string& what);

/// The key under which two names land in one folder on a case-insensitive file system (macOS,
/// Windows): the name in ASCII lower case. Names read from one file are refused when their keys
/// collide, so that no two outputs ever share a folder.
std::string folderKey(std::string_view name);

}  // namespace myoknee::io
