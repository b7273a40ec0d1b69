// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The rule for tests that need an external tool (node and the pinned npm checkers, Blender,
// PrusaSlicer, chromium): a missing tool is a failure, since `make test` installs every one
// (scripts/bootstrap), unless CHIMERA_ALLOW_SKIP=1 turns it into a skip. Header-only; needs
// tests/cli/process.hpp.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "../cli/process.hpp"

namespace chimera::test {

inline bool allow_skip() {
  const char* v = std::getenv("CHIMERA_ALLOW_SKIP");
  return v && std::string(v) == "1";
}

// "" when PROGRAM is on PATH, else what is missing and how to get it.
inline std::string missing_program(const std::string& program) {
  return on_path(program) ? std::string() : program + " is not on PATH (scripts/bootstrap installs it)";
}

}  // namespace chimera::test

// In a TEST body: fails (or, with CHIMERA_ALLOW_SKIP=1, skips) when MISSING, a string that says
// what is missing, is not empty.
#define CHIMERA_REQUIRE_TOOL(MISSING)                                                                    \
  do {                                                                                                   \
    const std::string chimera_missing_ = (MISSING);                                                      \
    if (!chimera_missing_.empty()) {                                                                     \
      if (::chimera::test::allow_skip()) GTEST_SKIP() << chimera_missing_ << " (skipped: CHIMERA_ALLOW_SKIP=1)"; \
      FAIL() << chimera_missing_ << "; run scripts/bootstrap, or set CHIMERA_ALLOW_SKIP=1 to skip";     \
    }                                                                                                    \
  } while (0)
