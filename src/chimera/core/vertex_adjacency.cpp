// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/core/vertex_adjacency.hpp"

#include <algorithm>

namespace chimera {

VertexAdjacency vertex_adjacency(const MatrixX3i& F, int nv) {
  // Counting sort of the two other corners of every face corner, then sorted and deduplicated per
  // vertex (each interior edge is seen from both of its faces).
  std::vector<int> off(nv + 1, 0), nbr;
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) off[F(f, k) + 1] += 2;
  for (int v = 0; v < nv; ++v) off[v + 1] += off[v];
  nbr.resize(off[nv]);
  std::vector<int> fill(off.begin(), off.end() - 1);
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int v = F(f, k);
      nbr[fill[v]++] = F(f, (k + 1) % 3);
      nbr[fill[v]++] = F(f, (k + 2) % 3);
    }
  VertexAdjacency a;
  a.off.assign(nv + 1, 0);
  a.nbr.reserve(nbr.size() / 2);
  for (int v = 0; v < nv; ++v) {
    auto b = nbr.begin() + off[v], e = nbr.begin() + off[v + 1];
    std::sort(b, e);
    e = std::unique(b, e);
    a.nbr.insert(a.nbr.end(), b, e);
    a.off[v + 1] = static_cast<int>(a.nbr.size());
  }
  return a;
}

std::vector<int> k_ring(const VertexAdjacency& adj, const std::vector<int>& start, int rings) {
  const int nv = adj.num_vertices();
  std::vector<char> in(nv, 0);
  std::vector<int> frontier, all;
  for (int v : start)
    if (v >= 0 && v < nv && !in[v]) in[v] = 1, frontier.push_back(v), all.push_back(v);
  for (int r = 0; r < rings && !frontier.empty(); ++r) {  // breadth first, one ring at a time
    std::vector<int> next;
    for (int v : frontier)
      for (int u : adj.neighbours(v))
        if (!in[u]) in[u] = 1, next.push_back(u), all.push_back(u);
    frontier.swap(next);
  }
  std::sort(all.begin(), all.end());
  return all;
}

std::vector<int> k_ring(const MatrixX3i& F, int num_vertices, const std::vector<int>& start, int rings) {
  return k_ring(vertex_adjacency(F, num_vertices), start, rings);
}

}  // namespace chimera
