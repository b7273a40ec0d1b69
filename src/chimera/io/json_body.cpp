// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/io/json_body.hpp"

#include <algorithm>
#include <string>

namespace chimera::io {

int json_nesting_depth(std::string_view s) {
  int depth = 0, deepest = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (in_string) {
      if (c == '\\') ++i;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return deepest;
}

Result<nlohmann::json> parse_json_body(std::string_view body, const JsonBodyLimits& lim) {
  auto refuse = [](const std::string& why) { return bad_input("", "bad JSON: " + why); };
  if (body.size() > lim.max_bytes)
    return refuse("a body of " + std::to_string(body.size()) + " bytes exceeds the limit of " +
                  std::to_string(lim.max_bytes));
  // Before parsing: the depth is measured on the text, so nothing deeper is ever built.
  if (json_nesting_depth(body) > lim.max_depth)
    return refuse("the body nests deeper than " + std::to_string(lim.max_depth) + " levels");
  nlohmann::json j = nlohmann::json::parse(body.begin(), body.end(), nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return refuse("the body is not JSON");
  if (!j.is_object()) return refuse("the body must be a JSON object");
  return j;
}

}  // namespace chimera::io
