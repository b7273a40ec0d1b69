// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Where the library's diagnostic lines (core/trace.hpp) go: stderr, when the environment variable
// asks for them (CHIMERA_DEBUG_FABRICATE: fabricate's sites, pieces, poses, supports and cuts;
// CHIMERA_FRAME_DEBUG: ingest's geometry frame). Otherwise no sink, and the library formats nothing.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "chimera/core/trace.hpp"

namespace chimera::app {

inline Trace stderr_trace_if(const char* environment_variable) {
  if (!std::getenv(environment_variable)) return {};
  return [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
}

}  // namespace chimera::app
