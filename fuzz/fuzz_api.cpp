// SPDX-License-Identifier: GPL-3.0-or-later
// libFuzzer target: a studio request body through io::parse_json_body, the parser every JSON route
// of `chimera serve` gets its body from (studio.cpp calls it before routing). Besides not crashing,
// a refusal must be a one-line BadInput "bad JSON: ..." and an accepted body must be what the
// routes rely on without re-checking: one object, within the size limit and, measured on the
// parsed tree (independently of the text scan that enforced it), within the depth limit.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "chimera/io/json_body.hpp"

namespace {

int tree_depth(const nlohmann::json& j) {
  if (!j.is_structured()) return 0;
  int d = 0;
  for (const auto& v : j) d = std::max(d, tree_depth(v));  // bounded by the limit under test
  return d + 1;
}

[[noreturn]] void finding(const char* what) {
  std::fprintf(stderr, "%s\n", what);
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace chimera::io;
  const std::string_view body(reinterpret_cast<const char*>(data), size);
  JsonBodyLimits lim;
  lim.max_bytes = 4096;  // small, so that libFuzzer's inputs (-max_len=65536) also cross it
  lim.max_depth = 6;
  auto r = parse_json_body(body, lim);
  if (!r) {
    const auto& e = r.error();
    if (e.kind != chimera::ErrorKind::BadInput || e.message.rfind("bad JSON: ", 0) != 0 ||
        e.message.find('\n') != std::string::npos)
      finding("refusal that is not a one-line BadInput \"bad JSON: ...\"");
    return 0;
  }
  if (size > lim.max_bytes) finding("accepted a body over the size limit");
  if (!r->is_object()) finding("accepted a body that is not an object");
  if (tree_depth(*r) > lim.max_depth) finding("accepted a body deeper than the depth limit");
  // What the routes do with it next: look fields up and serialize it (job params, replies).
  (void)r->dump();
  (void)r->contains("name");
  return 0;
}
