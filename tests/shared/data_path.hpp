// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// A file of the bundled data (data/, CHIMERA_DATA_DIR), for the tests that read it.
#include <filesystem>
#include <string>

namespace chimera_test {
inline std::filesystem::path data(const std::string& rel) { return std::filesystem::path(CHIMERA_DATA_DIR) / rel; }
}  // namespace chimera_test
