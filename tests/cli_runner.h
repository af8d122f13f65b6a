// Running the built myoknee tool from tests, as users run it, with its output captured.
#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <string>
#include <vector>

namespace myoknee::test {

struct RunResult {
  int exitCode = -1;
  std::string output;  ///< stdout and stderr together
};

inline std::string quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

inline std::string readText(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Runs `myoknee <args>` (the binary MYOKNEE_CLI) with stdout and stderr captured in
/// `<dir>/cli-output.txt`, removed afterwards.
inline RunResult runCliVector(const std::filesystem::path& dir, const std::vector<std::string>& args) {
  const std::filesystem::path out = dir / "cli-output.txt";
  std::string command = quoted(MYOKNEE_CLI);
  for (const auto& a : args) command += " " + quoted(a);
  command += " > " + quoted(out.string()) + " 2>&1";
  const int status = std::system(command.c_str());
  RunResult r;
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.output = readText(out);
  std::filesystem::remove(out);
  return r;
}

inline RunResult runCli(const std::filesystem::path& dir, std::initializer_list<std::string> args) {
  return runCliVector(dir, std::vector<std::string>(args));
}

}  // namespace myoknee::test
