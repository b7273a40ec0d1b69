// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Single- or multi-source shortest paths over a graph with non-negative edge lengths.
// Source: E. W. Dijkstra, "A note on two problems in connexion with graphs", Numerische
// Mathematik 1, 1959, with a binary heap and lazy deletion (stale heap entries are skipped).
#include <functional>
#include <limits>
#include <queue>
#include <utility>
#include <vector>

namespace chimera {

struct ShortestPaths {
  std::vector<double> distance;  // n: to the nearest source; infinity where unreachable
  std::vector<int> predecessor;  // n: the previous node on a shortest path; -1 at sources and unreached nodes
};

// Nodes are 0..n-1. `neighbours(i, visit)` calls visit(j, length) for every edge from i to j, with
// length >= 0; it may skip edges to leave nodes out of the graph. Ties keep the first path found
// (the heap is ordered by (distance, node)). Preconditions: every source in 0..n-1.
template <class Neighbours>
ShortestPaths shortest_paths(int n, const std::vector<int>& sources, Neighbours&& neighbours) {
  ShortestPaths out;
  out.distance.assign(n, std::numeric_limits<double>::infinity());
  out.predecessor.assign(n, -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
  for (int s : sources) out.distance[s] = 0.0, heap.emplace(0.0, s);
  while (!heap.empty()) {
    // Plain locals, not a structured binding: a lambda cannot capture a binding before C++20, and
    // clang 14 (the sanitized build) refuses it.
    const double d = heap.top().first;
    const int i = heap.top().second;
    heap.pop();
    if (d > out.distance[i]) continue;
    neighbours(i, [&](int j, double length) {
      const double nd = d + length;
      if (nd < out.distance[j]) {
        out.distance[j] = nd;
        out.predecessor[j] = i;
        heap.emplace(nd, j);
      }
    });
  }
  return out;
}

}  // namespace chimera
