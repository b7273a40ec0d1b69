// SPDX-License-Identifier: GPL-3.0-or-later
// libFuzzer target: OFF bytes through io::load_model, as `chimera inspect FILE.off`.
#include "fuzz_load.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return chimera::fuzz::load_bytes(data, size, "off");
}
