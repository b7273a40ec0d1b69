// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The pinned external checkers in tests/external (Khronos glTF-Validator: validate.mjs; three.js
// GLTFLoader: three_load.mjs), run through node; shared by every test that checks an exported
// file (header-only). Needs tests/cli/process.hpp and CHIMERA_TEST_DIR.
#include <nlohmann/json.hpp>
#include <filesystem>
#include <string>
#include <vector>

#include "../cli/process.hpp"

namespace chimera::test {

inline std::filesystem::path external_dir() { return std::filesystem::path(CHIMERA_TEST_DIR) / "external"; }

// Empty when node and the pinned npm packages are there; otherwise what is missing.
inline std::string missing_node_tools() {
  if (!on_path("node")) return "node is not on PATH";
  for (const char* pkg : {"gltf-validator", "three"})
    if (!std::filesystem::exists(external_dir() / "node_modules" / pkg / "package.json"))
      return std::string("tests/external/node_modules/") + pkg + " is missing";
  return "";
}

// Runs `node tests/external/SCRIPT ARGS...` and parses what it prints as JSON (null when it
// prints none); the exit code and a description of the run go to the optional outputs.
inline nlohmann::json node_json(const std::string& script, std::vector<std::string> args, int* exit_code = nullptr,
                                std::string* log = nullptr) {
  args.insert(args.begin(), {"node", (external_dir() / script).string()});
  const RunResult r = run(args);
  if (exit_code) *exit_code = r.exit_code;
  if (log) *log = describe(args, r);
  try {
    return nlohmann::json::parse(r.out);
  } catch (const std::exception&) {
    return nlohmann::json();
  }
}

}  // namespace chimera::test
