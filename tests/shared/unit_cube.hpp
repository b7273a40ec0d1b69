// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The unit cube [0,1]^3 as 12 outward-oriented triangles on 8 shared vertices (header-only).
#include "chimera/core/mesh.hpp"

namespace chimera::test_shapes {

inline Mesh unit_cube() {
  Mesh m;
  m.V.resize(8, 3);
  m.V << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1;
  m.F.resize(12, 3);
  m.F << 0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4, 1, 2, 6, 1, 6, 5, 2, 3, 7, 2, 7, 6, 3, 0, 4, 3, 4, 7;
  return m;
}

}  // namespace chimera::test_shapes
