// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/io/api_request.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <map>
#include <set>

namespace chimera::io {

namespace {

using json = nlohmann::json;

// Nesting depth of the JSON text, strings skipped; measured before parsing so a body of a million
// '[' never reaches the parser's recursion or allocates its tree.
int nesting_depth(std::string_view s) {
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

[[noreturn]] void fail(const std::string& m) { throw InputError(m); }

std::string string_field(const json& j, const char* key, std::size_t max_length) {
  const json& v = j.at(key);
  if (!v.is_string()) fail(std::string("'") + key + "' must be a string");
  const std::string s = v.get<std::string>();
  if (s.size() > max_length) fail(std::string("'") + key + "' is longer than " + std::to_string(max_length) + " bytes");
  return s;
}

std::string name_field(const json& j, const char* key, const ApiLimits& lim) {
  std::string s = string_field(j, key, lim.max_name);
  if (!valid_entry_name(s, lim.max_name))
    fail(std::string("'") + key + "' is not a valid name (letters, digits, '_', '-', '.', not starting with '.')");
  return s;
}

long long integer_field(const json& j, const char* key, long long lo, long long hi) {
  const json& v = j.at(key);
  if (!v.is_number_integer()) fail(std::string("'") + key + "' must be an integer");
  // Unsigned values above INT64_MAX would wrap in get<long long>.
  if (v.is_number_unsigned() && v.get<std::uint64_t>() > static_cast<std::uint64_t>(hi))
    fail(std::string("'") + key + "' must be in " + std::to_string(lo) + ".." + std::to_string(hi));
  const long long x = v.get<long long>();
  if (x < lo || x > hi) fail(std::string("'") + key + "' must be in " + std::to_string(lo) + ".." + std::to_string(hi));
  return x;
}

const std::set<std::string>& part_labels() {
  static const std::set<std::string> labels = {
      "torso", "neck", "head", "tail", "jaw", "arm", "leg", "foreleg", "hindleg", "wing", "ear",
      "arm.L", "arm.R", "leg.L", "leg.R", "foreleg.L", "foreleg.R", "hindleg.L", "hindleg.R",
      "wing.L", "wing.R", "ear.L", "ear.R"};
  return labels;
}

ApiRequest parse(std::string_view body, const ApiLimits& lim) {
  if (body.size() > lim.max_bytes)
    fail("request of " + std::to_string(body.size()) + " bytes exceeds the limit of " + std::to_string(lim.max_bytes));
  if (nesting_depth(body) > lim.max_depth)
    fail("request nests deeper than " + std::to_string(lim.max_depth) + " levels");
  const json j = json::parse(body.begin(), body.end(), nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) fail("request is not valid JSON");
  if (!j.is_object()) fail("request must be a JSON object");

  ApiRequest r;
  if (!j.contains("op")) fail("missing 'op'");
  r.op = string_field(j, "op", 16);
  static const std::map<std::string, std::set<std::string>> allowed = {
      {"inspect", {}},
      {"merge", {"donor", "part", "at_joint", "scale"}},
      {"remove", {"part"}},
      {"evolve", {"suggestions", "picks", "seed"}},
      {"animate", {"clip"}},
      {"fabricate", {}},
  };
  const auto op = allowed.find(r.op);
  if (op == allowed.end()) fail("unknown op '" + r.op + "'");
  for (const auto& [key, value] : j.items())
    if (key != "op" && key != "entry" && !op->second.count(key))
      fail("'" + key + "' is not a field of op '" + r.op + "'");

  if (!j.contains("entry")) fail("missing 'entry'");
  r.entry = name_field(j, "entry", lim);
  if (r.op == "merge" || r.op == "remove") {
    if (!j.contains("part")) fail("missing 'part'");
    r.part = string_field(j, "part", 32);
    if (!part_labels().count(r.part)) fail("'part' is not a part label: '" + r.part + "'");
  }
  if (r.op == "merge") {
    if (!j.contains("donor")) fail("missing 'donor'");
    r.donor = name_field(j, "donor", lim);
    if (j.contains("at_joint")) r.at_joint = string_field(j, "at_joint", lim.max_name);
    if (j.contains("scale")) {
      const json& s = j.at("scale");
      if (!s.is_number()) fail("'scale' must be a number");
      r.scale = s.get<double>();
      if (!std::isfinite(r.scale) || r.scale < lim.min_scale || r.scale > lim.max_scale)
        fail("'scale' must be in " + std::to_string(lim.min_scale) + ".." + std::to_string(lim.max_scale));
    }
  }
  if (r.op == "evolve") {
    if (j.contains("suggestions")) r.suggestions = static_cast<int>(integer_field(j, "suggestions", 1, lim.max_suggestions));
    if (j.contains("seed")) {
      const json& s = j.at("seed");
      if (!s.is_number_unsigned() && !(s.is_number_integer() && s.get<long long>() >= 0))
        fail("'seed' must be a non-negative integer");
      r.seed = s.get<std::uint64_t>();
    }
    if (j.contains("picks")) {
      const json& p = j.at("picks");
      if (!p.is_array()) fail("'picks' must be an array of integers");
      if (p.size() > static_cast<std::size_t>(r.suggestions)) fail("'picks' has more entries than 'suggestions'");
      std::set<int> seen;
      for (const json& v : p) {
        if (!v.is_number_integer()) fail("'picks' must be an array of integers");
        const long long x = v.is_number_unsigned() && v.get<std::uint64_t>() > 1u << 30 ? -1 : v.get<long long>();
        if (x < 0 || x >= r.suggestions) fail("'picks' entries must be in 0.." + std::to_string(r.suggestions - 1));
        if (!seen.insert(static_cast<int>(x)).second) fail("'picks' lists " + std::to_string(x) + " twice");
        r.picks.push_back(static_cast<int>(x));
      }
    }
  }
  if (r.op == "animate") {
    if (!j.contains("clip")) fail("missing 'clip'");
    r.clip = string_field(j, "clip", lim.max_name);
    if (r.clip.empty()) fail("'clip' is empty");
  }
  return r;
}

}  // namespace

bool valid_entry_name(std::string_view name, std::size_t max_length) {
  if (name.empty() || name.size() > max_length || name[0] == '.') return false;
  for (const char c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) return false;
  return true;
}

Result<ApiRequest> parse_api_request(std::string_view body, const ApiLimits& limits) {
  return guard("request", [&] { return parse(body, limits); });
}

}  // namespace chimera::io
