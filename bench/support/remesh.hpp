// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Remeshing for bench_scaling: one character at 5k, 20k, 80k and 320k triangles. Decimation to the
// smallest size, then Loop subdivision (each level multiplies the face count by exactly 4), so every
// size is the same smooth surface and the sizes are a clean geometric series.
#include "chimera/core/mesh.hpp"
#include "chimera/core/status.hpp"

namespace chimera::bench {

// Shortest-edge-first collapses at edge midpoints down to about `faces` triangles (regular
// triangles, as the curve skeleton's decimation does). In: a closed oriented 2-manifold.
Result<Mesh> decimate_to(const Mesh& in, int faces);

// `levels` rounds of Loop subdivision: #F grows by 4^levels, the surface stays smooth (approximating).
Result<Mesh> loop_subdivide(const Mesh& in, int levels);

}  // namespace chimera::bench
