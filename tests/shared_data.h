// Locating ../shared/data for reference tests; tests skip with a clear message when it is absent.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace myoknee::test {

/// The shared data folder: $MYOKNEE_DATA, else <source>/../shared/data.
inline std::filesystem::path sharedDataDir() {
  if (const char* env = std::getenv("MYOKNEE_DATA")) return env;
  return std::filesystem::path(MYOKNEE_SOURCE_DIR) / ".." / "shared" / "data";
}

/// Full path of a file under the shared data folder (e.g. "dm/DM.osim").
inline std::string dataPath(const std::string& relative) { return (sharedDataDir() / relative).lexically_normal().string(); }

/// A fresh empty temporary directory for a test's outputs.
inline std::filesystem::path tempDir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() / ("myoknee-test-" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace myoknee::test

/// Skips the current test unless the shared data file exists.
#define MYOKNEE_REQUIRE_DATA(relative)                                                         \
  do {                                                                                          \
    if (!std::filesystem::exists(::myoknee::test::dataPath(relative)))                          \
      GTEST_SKIP() << "shared data not found: " << ::myoknee::test::dataPath(relative)          \
                   << " (set MYOKNEE_DATA or place ../shared/data beside the checkout)";        \
  } while (0)
