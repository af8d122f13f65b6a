// Locating ../shared/data for reference tests; tests skip with a clear message when it is absent.
#pragma once

#include <gtest/gtest.h>

#include "myoknee/error.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

namespace myoknee::test {

/// The shared data folder: $MYOKNEE_DATA, else <source>/../shared/data.
inline std::filesystem::path sharedDataDir() {
  if (const char* env = std::getenv("MYOKNEE_DATA")) return env;
  return std::filesystem::path(MYOKNEE_SOURCE_DIR) / ".." / "shared" / "data";
}

/// Full path of a file under the shared data folder (e.g. "dm/DM.osim").
inline std::string dataPath(const std::string& relative) { return (sharedDataDir() / relative).lexically_normal().string(); }

/// A fresh empty temporary directory for a test's outputs, inside this build tree (two checkouts
/// testing at once do not share it).
inline std::filesystem::path tempDir(const std::string& name) {
  auto dir = std::filesystem::path(MYOKNEE_TEST_TMP_DIR) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

/// Writes `content` to `path` byte for byte (for the bad-input files tests make).
inline void writeText(const std::filesystem::path& path, const std::string& content) {
  std::ofstream(path, std::ios::binary) << content;
}

/// True under CI (environment CI set to anything but "", "0" or "false"): there every reference
/// must run, so a test that would skip for missing data or tools fails instead.
inline bool underCi() {
  const char* ci = std::getenv("CI");
  if (!ci) return false;
  const std::string v = ci;
  return !(v.empty() || v == "0" || v == "false" || v == "FALSE" || v == "False");
}

/// Runs `f`, expects an InputError, and checks that its message holds every piece.
inline void expectInputError(const std::function<void()>& f, const std::vector<std::string>& pieces) {
  try {
    f();
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    const std::string message = e.what();
    for (const auto& piece : pieces) EXPECT_NE(message.find(piece), std::string::npos) << "'" << piece << "' not in: " << message;
  }
}

}  // namespace myoknee::test

/// Skips the current test (fails it under CI) with `message`.
#define MYOKNEE_SKIP_OR_FAIL_UNDER_CI(message)                                                  \
  do {                                                                                          \
    if (::myoknee::test::underCi()) GTEST_FAIL() << "CI: " << message;                          \
    GTEST_SKIP() << message;                                                                    \
  } while (0)

/// Skips the current test unless the shared data file exists; under CI a missing file fails it.
#define MYOKNEE_REQUIRE_DATA(relative)                                                         \
  do {                                                                                          \
    if (!std::filesystem::exists(::myoknee::test::dataPath(relative)))                          \
      MYOKNEE_SKIP_OR_FAIL_UNDER_CI("shared data not found: " << ::myoknee::test::dataPath(relative) \
                   << " (set MYOKNEE_DATA or place ../shared/data beside the checkout)");      \
  } while (0)
