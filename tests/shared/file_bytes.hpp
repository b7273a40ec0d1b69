// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// A file's bytes written or read whole, for tests that make or inspect files (header-only; one
// copy, so that the test files of a unity build do not define it twice).
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace chimera_test {

inline void write_bytes(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

inline std::string read_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace chimera_test
