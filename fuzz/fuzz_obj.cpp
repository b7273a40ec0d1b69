// SPDX-License-Identifier: GPL-3.0-or-later
// libFuzzer target: OBJ bytes through io::load_model (assimp's importer, then our conversion and
// validation), as `chimera inspect FILE.obj`. io has no OBJ reader of its own.
#include "fuzz_load.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return chimera::fuzz::load_bytes(data, size, "obj");
}
