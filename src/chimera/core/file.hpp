// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Output that never leaves a partial file: write to a temporary sibling, then rename.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "chimera/core/status.hpp"

namespace chimera {

// Writes bytes to path atomically (temporary file in the same directory, fsync, rename).
Status write_file_atomic(const std::filesystem::path& path, const std::string& bytes);
// Calls write(tmp_path) to produce the file, then renames it into place; removes tmp on failure.
Status write_via_temporary(const std::filesystem::path& path,
                           const std::function<Status(const std::filesystem::path&)>& write);
// True for the names write_via_temporary gives its temporary files ("." NAME ".chimera.tmp-" PID
// "-" DIGITS), a pattern no other program uses: what a directory's owner may remove as debris.
bool is_temporary_sibling(const std::string& filename);
// Reads a whole file; a BadInput error names the file when it is missing or unreadable.
Result<std::vector<std::uint8_t>> read_file_bytes(const std::filesystem::path& path);
// Lower-case extension without the dot ("glb"); "" when none.
std::string lower_extension(const std::filesystem::path& path);

}  // namespace chimera
