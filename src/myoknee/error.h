// The error types of myoknee (DESIGN habit 7: three tiers).
//  - InputError: bad input (file, element or line, and what was expected). Thrown by readers,
//    by compile() and by stage set-up; the CLI prints it and exits non-zero.
//  - Per-frame numerical trouble is not an exception: it is recorded in a FrameStatus.
//  - Broken internal invariants are assert()s.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

namespace myoknee {

/// Bad user input. The message names the file, the element or line, and what was expected.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Builds the conventional message "<file>: <where>: <what>" (parts that are empty are left out).
inline std::string inputMessage(const std::string& file, const std::string& where, const std::string& what) {
  std::string m;
  if (!file.empty()) m += file + ": ";
  if (!where.empty()) m += where + ": ";
  return m + what;
}

/// `s` in single quotes for a message, shortened to 40 characters (then "...").
inline std::string inQuotes(std::string_view s) {
  constexpr std::size_t maxLength = 40;
  const bool shorten = s.size() > maxLength;
  std::string out;
  out.reserve(maxLength + 5);
  out.push_back('\'');
  out.append(shorten ? s.substr(0, maxLength) : s);
  if (shorten) out.append("...");
  out.push_back('\'');
  return out;
}

}  // namespace myoknee
