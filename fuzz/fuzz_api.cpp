// SPDX-License-Identifier: GPL-3.0-or-later
// libFuzzer target: a studio API request body through io::parse_api_request. Besides not crashing,
// an accepted request must satisfy what the handlers rely on without re-checking.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "chimera/io/api_request.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace chimera::io;
  const std::string_view body(reinterpret_cast<const char*>(data), size);
  const ApiLimits lim;
  auto r = parse_api_request(body, lim);
  if (!r) {
    if (r.error().message.empty() || r.error().kind != chimera::ErrorKind::BadInput) {
      std::fprintf(stderr, "refusal without a message or not BadInput: %s\n", r.error().message.c_str());
      std::abort();
    }
    return 0;
  }
  const ApiRequest& q = *r;
  bool ok = valid_entry_name(q.entry) && (q.donor.empty() || valid_entry_name(q.donor)) &&
            std::isfinite(q.scale) && q.scale >= lim.min_scale && q.scale <= lim.max_scale &&
            q.suggestions >= 1 && q.suggestions <= lim.max_suggestions && q.picks.size() <= std::size_t(q.suggestions);
  for (int p : q.picks) ok = ok && p >= 0 && p < q.suggestions;
  if (q.op == "merge") ok = ok && !q.donor.empty() && !q.part.empty();
  if (!ok) {
    std::fprintf(stderr, "accepted request violates its invariants\n");
    std::abort();
  }
  return 0;
}
