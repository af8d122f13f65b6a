#include "myoknee/io/folder_lock.h"

#include "myoknee/error.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string>
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

namespace myoknee::io {

namespace {

/// Opens and locks `path`; -1 when another process holds a conflicting lock. The holder of an
/// exclusive lock writes its pid into the file, so that the message can name it.
int lockFile(const std::string& path, bool shared, const std::string& folder) {
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw InputError(inputMessage(folder, "", std::string("cannot create the lock file .myoknee-lock: ") + std::strerror(errno)));
  if (::flock(fd, (shared ? LOCK_SH : LOCK_EX) | LOCK_NB) != 0) {
    char buf[32] = {0};
    const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
    ::close(fd);
    std::string pid = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
    while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
    throw InputError(inputMessage(folder, "", "another myoknee run" + (pid.empty() ? std::string() : " (process " + pid + ")") +
                                                  " is writing this output folder; wait for it to end, or choose another --out"));
  }
  if (!shared) {
    const std::string pid = std::to_string(::getpid()) + "\n";
    if (::ftruncate(fd, 0) == 0) (void)::pwrite(fd, pid.data(), pid.size(), 0);
  }
  return fd;
}

}  // namespace

FolderLock::FolderLock(const std::string& folder, bool shared, const std::string& shardName) {
  std::filesystem::create_directories(folder);
  const std::filesystem::path dir(folder);
  fd_ = lockFile((dir / ".myoknee-lock").string(), shared, folder);
  if (shared && !shardName.empty()) {
    try {
      shardFd_ = lockFile((dir / (".myoknee-lock-" + shardName)).string(), false, folder);
    } catch (...) {
      ::close(fd_);
      throw;
    }
  }
}

FolderLock::~FolderLock() {
  if (shardFd_ >= 0) ::close(shardFd_);
  if (fd_ >= 0) ::close(fd_);
}

}  // namespace myoknee::io
