// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The one JSON request body the studio's HTTP API accepts (POST /api), parsed and validated
// before anything touches the repository: untrusted bytes from a browser go through here only.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "chimera/core/status.hpp"

namespace chimera::io {

struct ApiRequest {
  std::string op;        // "inspect", "merge", "remove", "evolve", "animate", "fabricate"
  std::string entry;     // repository entry the operation reads (all ops)
  std::string donor;     // merge: entry the part comes from
  std::string part;      // merge/remove: part label ("head", "arm.L", "tail", ...)
  std::string at_joint;  // merge: joint of `entry` to attach at; empty = the part's own site
  double scale = 1.0;    // merge: user scale of the donor part
  int suggestions = 12;  // evolve: suggestions per generation (the paper's gallery shows 12)
  std::vector<int> picks;  // evolve: indices (0..suggestions-1) the user chose last generation
  std::uint64_t seed = 0;  // evolve: random seed, so a session can be replayed
  std::string clip;      // animate: clip name
};

struct ApiLimits {
  std::size_t max_bytes = 1 << 16;  // a request is a few hundred bytes; 64 KiB leaves room and caps memory
  int max_depth = 4;                // the format nests 2 levels; deeper input is refused before parsing
  std::size_t max_name = 128;       // entry/joint/clip names: file names in the repository
  int max_suggestions = 64;         // one gallery page; each suggestion costs a merge
  double min_scale = 0.05, max_scale = 20.0;  // beyond these a part is invisible or swallows the body
};

// Parses and validates `body`; every problem is a BadInput error naming the field. Unknown keys
// are refused (a typo must not silently fall back to a default).
Result<ApiRequest> parse_api_request(std::string_view body, const ApiLimits& limits = {});

// True for names a request may use for repository entries: [A-Za-z0-9_.-], not starting with '.',
// so a name can never leave the repository directory.
bool valid_entry_name(std::string_view name, std::size_t max_length = 128);

}  // namespace chimera::io
