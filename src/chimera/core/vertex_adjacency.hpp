// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The vertices joined to each vertex by an edge of a triangle mesh, and the rings of vertices
// around a set (the k-ring neighbourhood: every vertex within k edges).
#include <Eigen/Core>
#include <span>
#include <vector>

#include "chimera/core/mesh.hpp"

namespace chimera {

// Compressed rows: the neighbours of v are nbr[off[v] .. off[v+1]), ascending and distinct.
struct VertexAdjacency {
  std::vector<int> off;  // #V + 1
  std::vector<int> nbr;
  int num_vertices() const { return off.empty() ? 0 : static_cast<int>(off.size()) - 1; }
  std::span<const int> neighbours(int v) const { return {nbr.data() + off[v], nbr.data() + off[v + 1]}; }
};

// F is #F by 3 with indices in 0..num_vertices-1 (precondition).
VertexAdjacency vertex_adjacency(const MatrixX3i& F, int num_vertices);

// The vertices within `rings` edges of `start` (start included, entries outside 0..#V-1 ignored),
// ascending. rings <= 0 gives the start vertices alone.
std::vector<int> k_ring(const VertexAdjacency& adjacency, const std::vector<int>& start, int rings);
std::vector<int> k_ring(const MatrixX3i& F, int num_vertices, const std::vector<int>& start, int rings);

}  // namespace chimera
