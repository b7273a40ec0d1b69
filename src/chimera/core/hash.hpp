// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Content hashes, used to recognise an input that was ingested before.
#include <filesystem>
#include <string>
#include <vector>

#include "chimera/core/status.hpp"

namespace chimera {

// Lower-case hex SHA-256 of a byte string.
std::string sha256_hex(const std::string& bytes);
// SHA-256 over the contents of several files in the given order (a model plus its animation files).
Result<std::string> sha256_files(const std::vector<std::filesystem::path>& files);

}  // namespace chimera
