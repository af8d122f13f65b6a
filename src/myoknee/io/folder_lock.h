// One writer per output folder: an advisory lock (flock) on "<folder>/.myoknee-lock", held while
// the object lives and released by the system when the process ends, however it ends. A second
// `myoknee study` into the folder of a running one is refused instead of replacing its outputs.
#pragma once

#include <string>

namespace myoknee::io {

class FolderLock {
 public:
  /// Locks `folder` (created when missing): exclusively, or `shared` by the shards of one study,
  /// which then also lock "<folder>/.myoknee-lock-<shardName>" exclusively (two processes running
  /// the same shard conflict, two shards do not; a shard and an unsharded run do). Throws
  /// InputError naming the folder, and the process holding it when known, on a conflict.
  FolderLock(const std::string& folder, bool shared = false, const std::string& shardName = "");
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1, shardFd_ = -1;
};

}  // namespace myoknee::io
