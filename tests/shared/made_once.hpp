// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// A directory of expensive test inputs made once and shared by the tests that ctest runs as
// separate processes (one per test, in parallel with -j). The first process to take the lock
// makes it in a temporary sibling and renames it into place; the others wait on the lock and reuse
// it. The key names everything the contents depend on (the chimera binary's size and time, the
// input files'), so a rebuild or a changed input makes a new directory and the stale ones go.
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>
#include <functional>
#include <string>
#include <system_error>

namespace chimera::test {

// "size-mtime" of a file, for a made_once key; "missing" when it does not exist.
inline std::string file_stamp(const std::filesystem::path& p) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(p, ec);
  if (ec) return "missing";
  const auto time = std::filesystem::last_write_time(p, ec).time_since_epoch().count();
  return std::to_string(size) + "-" + std::to_string(time);
}

// root/<name>-<hash of key>, made by make(dir) unless a previous process already made it. Returns
// the directory, or an empty path when make returned false (nothing is kept then, so the next
// process tries again).
inline std::filesystem::path made_once(const std::filesystem::path& root, const std::string& name, const std::string& key,
                                       const std::function<bool(const std::filesystem::path&)>& make) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(root, ec);
  const std::string prefix = name + "-";
  const fs::path dir = root / (prefix + std::to_string(std::hash<std::string>{}(key)));
  const int lock = ::open((root / (name + ".lock")).c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock < 0 || ::flock(lock, LOCK_EX) != 0) {
    if (lock >= 0) ::close(lock);
    return {};
  }
  if (!fs::is_directory(dir)) {
    for (const auto& e : fs::directory_iterator(root, ec))
      if (e.path().filename().string().rfind(prefix, 0) == 0 && e.is_directory()) fs::remove_all(e.path(), ec);
    const fs::path tmp = root / (prefix + "tmp");
    fs::create_directories(tmp, ec);
    if (make(tmp)) fs::rename(tmp, dir, ec);
    fs::remove_all(tmp, ec);
  }
  ::flock(lock, LOCK_UN);
  ::close(lock);
  return fs::is_directory(dir) ? dir : fs::path();
}

}  // namespace chimera::test
