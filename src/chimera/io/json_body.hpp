// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The one parser in front of every JSON route of the studio's HTTP API (evolve, animate, fabricate,
// jobs, session, selection): untrusted bytes from a browser are measured, then parsed here, and
// the routes only ever see the parsed object. The routes check their own fields on that object.
#include <cstddef>
#include <string_view>

#include <nlohmann/json.hpp>

#include "chimera/core/status.hpp"

namespace chimera::io {

struct JsonBodyLimits {
  // The largest real request, a fabricate request with a poses object and pins, is a few KiB;
  // 64 KiB leaves room and caps what one request can make the parser allocate.
  std::size_t max_bytes = 64u << 10;
  // The deepest real request nests 7 levels (fabricate: body, poses, poses[], pose, joints, JOINT,
  // rotation[]); 16 leaves room and keeps a body of '[' from building a deep tree.
  int max_depth = 16;
};

// Nesting depth of a JSON text (strings skipped), measured in one pass without recursion and
// without parsing, so a megabyte of '[' costs nothing. 0 for a bare scalar.
int json_nesting_depth(std::string_view text);

// Parses `body` as one JSON object within `limits`. Every refusal is a BadInput error whose
// message starts with "bad JSON: " (over the size, too deep, not JSON, not an object).
Result<nlohmann::json> parse_json_body(std::string_view body, const JsonBodyLimits& limits = {});

}  // namespace chimera::io
