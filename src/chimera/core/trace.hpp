// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Optional diagnostic lines from the library, which never prints nor reads the environment: an
// options struct carries a Trace, and the program that wants the lines connects it (the CLI sends
// them to stderr when CHIMERA_DEBUG_FABRICATE or CHIMERA_FRAME_DEBUG is set, app/trace_sink.hpp).
#include <cstdio>
#include <functional>
#include <string>

namespace chimera {

// Receives one diagnostic line, without its newline. Empty: nobody listens.
using Trace = std::function<void(const std::string& line)>;

// Formats printf-style and hands the line to t; does nothing, not even the formatting, when t is
// empty. A trailing newline of the format is dropped.
template <class... Args>
void trace(const Trace& t, const char* format, Args... args) {
  if (!t) return;
  char small[256];
  const int n = std::snprintf(small, sizeof small, format, args...);
  if (n < 0) return;
  std::string line;
  if (static_cast<size_t>(n) < sizeof small) {
    line.assign(small, static_cast<size_t>(n));
  } else {
    line.assign(static_cast<size_t>(n) + 1, '\0');
    std::snprintf(line.data(), line.size(), format, args...);
    line.resize(static_cast<size_t>(n));
  }
  if (!line.empty() && line.back() == '\n') line.pop_back();
  t(line);
}

}  // namespace chimera
