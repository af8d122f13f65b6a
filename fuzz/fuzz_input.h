// libFuzzer harness shared by the fuzz targets: the readers take file names, so the input bytes
// are written to a file (with the extension the reader dispatches on) in a private temporary
// folder, and the reader is called on it. InputError is the expected answer to bad bytes; any
// other exception escapes and libFuzzer reports it, as it reports crashes and sanitizer errors.
#pragma once

#include "myoknee/error.h"

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace myoknee::fuzz {

inline std::filesystem::path scratchDir() {
  static const std::filesystem::path dir = [] {
    const char* t = std::getenv("TMPDIR");
    std::filesystem::path d = std::filesystem::path(t && *t ? t : "/tmp") / ("myoknee-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

/// Writes the input to <scratch>/<name> and runs `read` on that path.
template <class Read>
int fuzzFile(const uint8_t* data, size_t size, const std::string& name, Read read) {
  const std::string path = (scratchDir() / name).string();
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    read(path);
  } catch (const InputError&) {
    // bad input, reported as such: the outcome we want
  }
  return 0;
}

}  // namespace myoknee::fuzz
