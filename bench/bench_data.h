// Locating the shared data for the benches, as the tests do (tests/shared_data.h): $MYOKNEE_DATA,
// else <source>/../shared/data. A bench whose data is absent skips with "shared data not found".
#pragma once

#include <cstdlib>
#include <filesystem>

namespace myoknee::bench {

/// The shared data folder: $MYOKNEE_DATA, else <source>/../shared/data.
inline std::filesystem::path sharedDataDir() {
  if (const char* env = std::getenv("MYOKNEE_DATA"); env && *env) return env;
  return std::filesystem::path(MYOKNEE_SOURCE_DIR) / ".." / "shared" / "data";
}

}  // namespace myoknee::bench
