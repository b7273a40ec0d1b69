// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/repo/dir_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace chimera::repo {

Result<DirLock> DirLock::acquire(const std::filesystem::path& dir) {
  const std::filesystem::path p = dir / kFileName;
  const int fd = ::open(p.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return internal_error(p.string(), std::string("cannot open the repository lock: ") + std::strerror(errno));
  while (::flock(fd, LOCK_EX) != 0) {
    if (errno == EINTR) continue;
    const int e = errno;
    ::close(fd);
    return internal_error(p.string(), std::string("cannot lock the repository: ") + std::strerror(e));
  }
  return DirLock(fd);
}

DirLock::~DirLock() {
  if (fd_ >= 0) ::close(fd_);  // closing the last descriptor releases the flock
}

}  // namespace chimera::repo
