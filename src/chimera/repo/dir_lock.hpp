// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// An exclusive advisory lock on a repository (flock(2) on DIR/.chimera-lock), held by whoever
// writes entry files or recovers from an interrupted write. Released when the holder exits, even
// by SIGKILL, so a dead writer never blocks the next one. Works between threads of one process
// too: each DirLock opens its own file description.
#include <filesystem>

#include "chimera/core/status.hpp"

namespace chimera::repo {

class DirLock {
 public:
  // Blocks until the lock is had. Creates DIR/.chimera-lock (the repository's own file).
  static Result<DirLock> acquire(const std::filesystem::path& dir);
  DirLock(DirLock&& o) noexcept : fd_(o.fd_) { o.fd_ = -1; }
  DirLock& operator=(DirLock&&) = delete;
  DirLock(const DirLock&) = delete;
  ~DirLock();

  static constexpr const char* kFileName = ".chimera-lock";

 private:
  explicit DirLock(int fd) : fd_(fd) {}
  int fd_ = -1;
};

}  // namespace chimera::repo
