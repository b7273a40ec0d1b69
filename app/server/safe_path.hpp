// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Which file, if any, a request path may read: only files under a served root. Refused are
// parent and dot segments, backslashes, NUL bytes, percent-encoded separators and dots (a second
// decoding layer would turn them into traversal), and anything whose canonical path (symlinks
// resolved) leaves the root.
#include <filesystem>
#include <string>

namespace chimera::studio {

struct PathCheck {
  int status = 200;     // 200, or the HTTP status of the refusal (400 malformed, 403 outside, 404 missing)
  std::string message;  // why it was refused
  std::filesystem::path file;  // the canonical file when status is 200
};

// raw_target: the request target as sent (before percent-decoding), used to refuse encoded
// separators and dots; relative: the decoded path below the root, without a leading '/'.
PathCheck resolve_under(const std::filesystem::path& root, const std::string& raw_target, const std::string& relative);

// Refusals that depend only on the raw target (percent-encoded '.', '/', '\\' or NUL; backslashes).
// Empty when acceptable, else the reason.
std::string refuse_raw_target(const std::string& raw_target);

// The Content-Type the studio sends a file of this extension with (octet-stream when unknown).
const char* content_type(const std::filesystem::path& p);

}  // namespace chimera::studio
