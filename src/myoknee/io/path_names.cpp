#include "myoknee/io/path_names.h"

#include "myoknee/error.h"
#include "myoknee/io/text_scan.h"

namespace myoknee::io {

namespace {
constexpr std::size_t kMaxNameBytes = 200;
}

std::string pathNameProblem(std::string_view name) {
  if (name.empty()) return "it is empty";
  if (name == "." || name == "..") return "it names a folder itself ('.' or '..')";
  for (unsigned char c : name) {
    if (c < 0x20 || c == 0x7f) return "it holds a control character (a line end, tab or other byte below 0x20)";
    if (c == '/' || c == '\\') return "it holds a path separator ('/' or '\\'); a name is one file or folder name";
    if (c == ':') return "it holds ':' (a drive or stream on Windows)";
    if (c == '<' || c == '>' || c == '"' || c == '|' || c == '?' || c == '*')
      return "it holds one of < > \" | ? * (not allowed in names on Windows)";
  }
  if (name.front() == ' ' || name.back() == ' ') return "it starts or ends with a space";
  if (name.front() == '.') return "it starts with '.' (hidden files, and the tool's own temporaries)";
  if (name.find(".tmp-") != std::string_view::npos) return "it holds '.tmp-' (the tool's temporary files, removed by the next run)";
  if (name.size() > kMaxNameBytes) return "it is longer than " + std::to_string(kMaxNameBytes) + " bytes";
  return {};
}

std::string pathNameMessage(std::string_view name, const std::string& what) {
  const std::string problem = pathNameProblem(name);
  if (problem.empty()) return {};
  return (what.empty() ? std::string() : what + " ") + "'" + text::printable(name.substr(0, 200)) + (name.size() > 200 ? "…" : "") + "' cannot be a file or folder name: " + problem;
}

void requirePathName(std::string_view name, const std::string& what, const std::string& file, const std::string& where) {
  const std::string m = pathNameMessage(name, what);
  if (!m.empty()) throw InputError(inputMessage(file, where, m));
}

std::string folderKey(std::string_view name) {
  std::string key(name);
  for (char& c : key)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return key;
}

}  // namespace myoknee::io
