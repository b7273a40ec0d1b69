// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/core/file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <random>

namespace chimera {

namespace fs = std::filesystem;

namespace {
constexpr const char* kTemporaryInfix = ".chimera.tmp-";

fs::path temporary_sibling(const fs::path& path) {
  std::random_device rd;
  const auto tag = std::to_string(::getpid()) + "-" + std::to_string(rd() % 1000000);
  return path.parent_path() / ("." + path.filename().string() + kTemporaryInfix + tag);
}
}  // namespace

bool is_temporary_sibling(const std::string& filename) {
  // "." NAME ".chimera.tmp-" PID "-" DIGITS, exactly as temporary_sibling makes it.
  if (filename.size() < 2 || filename[0] != '.') return false;
  const size_t at = filename.rfind(kTemporaryInfix);
  if (at == std::string::npos || at < 2) return false;
  const std::string tag = filename.substr(at + std::strlen(kTemporaryInfix));
  const size_t dash = tag.find('-');
  auto digits = [](const std::string& s) {
    return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
  };
  return dash != std::string::npos && digits(tag.substr(0, dash)) && digits(tag.substr(dash + 1));
}

Status write_via_temporary(const fs::path& path, const std::function<Status(const fs::path&)>& write) {
  const fs::path dir = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return bad_input(path.string(), "output directory does not exist");
  const fs::path tmp = temporary_sibling(path);
  Status s = write(tmp);
  if (!s.ok()) {
    fs::remove(tmp, ec);
    return s;
  }
  // fsync before rename, so a crash never exposes an empty file under the final name.
  const int fd = ::open(tmp.c_str(), O_RDONLY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    return internal_error(path.string(), "cannot rename temporary file into place");
  }
  return Status();
}

Status write_file_atomic(const fs::path& path, const std::string& bytes) {
  return write_via_temporary(path, [&](const fs::path& tmp) -> Status {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) return internal_error(path.string(), std::string("cannot create file: ") + std::strerror(errno));
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) return internal_error(path.string(), "write failed (disk full?)");
    return Status();
  });
}

Result<std::vector<std::uint8_t>> read_file_bytes(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return bad_input(path.string(), "no such file");
  if (fs::is_directory(path, ec)) return bad_input(path.string(), "is a directory, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) return bad_input(path.string(), "cannot open file");
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return bytes;
}

std::string lower_extension(const fs::path& path) {
  std::string e = path.extension().string();
  if (!e.empty() && e[0] == '.') e.erase(0, 1);
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e;
}

}  // namespace chimera
