// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The glTF reader's error helpers, shared by its files (gltf_read, gltf_container,
// gltf_accessor, gltf_primitive): a one-line InputError, converted to a Result by read_gltf, and
// numbers printed as a person would write them in such a line.
#include <sstream>
#include <string>

#include "chimera/core/status.hpp"

namespace chimera::io::gltf_detail {

[[noreturn]] inline void fail(const std::string& message) { throw InputError(message); }

inline std::string num(double d) {
  std::ostringstream s;
  s << d;
  return s.str();
}

}  // namespace chimera::io::gltf_detail
