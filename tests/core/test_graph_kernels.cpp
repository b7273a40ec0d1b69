// SPDX-License-Identifier: GPL-3.0-or-later
// UnionFind, shortest_paths and vertex_adjacency / k_ring against brute-force answers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <set>

#include "chimera/core/shortest_paths.hpp"
#include "chimera/core/union_find.hpp"
#include "chimera/core/vertex_adjacency.hpp"

using namespace chimera;

TEST(UnionFind, MatchesLabelPropagation) {
  std::mt19937 rng(1);
  const int n = 300;
  std::uniform_int_distribution<int> pick(0, n - 1);
  UnionFind uf(n);
  EXPECT_EQ(uf.size(), n);
  std::vector<int> label(n);
  for (int i = 0; i < n; ++i) label[i] = i;
  for (int e = 0; e < 200; ++e) {
    const int a = pick(rng), b = pick(rng);
    uf.unite(a, b);
    EXPECT_EQ(uf.find(a), uf.find(b));
    // Brute force: relabel every member of a's set with b's label.
    const int la = label[a], lb = label[b];
    for (int& l : label)
      if (l == la) l = lb;
    for (int x = 0; x < n; ++x)
      for (int y : {a, b, pick(rng)}) ASSERT_EQ(uf.find(x) == uf.find(y), label[x] == label[y]);
  }
  UnionFind two(2);
  two.unite(0, 1);
  EXPECT_EQ(two.find(0), 1);  // the second argument's root represents the union
}

TEST(ShortestPaths, MatchesFloydWarshall) {
  std::mt19937 rng(2);
  const int n = 60;
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<std::vector<std::pair<int, double>>> adj(n);
  std::vector<std::vector<double>> W(n, std::vector<double>(n, inf));
  std::uniform_int_distribution<int> pick(0, n - 1);
  std::uniform_real_distribution<double> len(0.0, 10.0);
  for (int e = 0; e < 150; ++e) {  // directed, sparse enough to leave some nodes unreachable
    const int a = pick(rng), b = pick(rng);
    const double w = e % 10 == 0 ? 0.0 : len(rng);
    adj[a].emplace_back(b, w);
    W[a][b] = std::min(W[a][b], w);
  }
  for (int i = 0; i < n; ++i) W[i][i] = 0;
  std::vector<std::vector<double>> D = W;
  for (int k = 0; k < n; ++k)
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) D[i][j] = std::min(D[i][j], D[i][k] + D[k][j]);
  auto graph = [&](int i, auto&& visit) {
    for (auto [j, w] : adj[i]) visit(j, w);
  };
  for (int s = 0; s < n; ++s) {
    const ShortestPaths sp = shortest_paths(n, {s}, graph);
    for (int j = 0; j < n; ++j) {
      if (std::isinf(D[s][j])) {
        EXPECT_TRUE(std::isinf(sp.distance[j]));
        EXPECT_EQ(sp.predecessor[j], -1);
        continue;
      }
      EXPECT_NEAR(sp.distance[j], D[s][j], 1e-9);
      if (j == s) {
        EXPECT_EQ(sp.predecessor[j], -1);
      } else {  // the predecessor is on a shortest path
        const int p = sp.predecessor[j];
        ASSERT_GE(p, 0);
        EXPECT_NEAR(sp.distance[p] + W[p][j], sp.distance[j], 1e-9);
      }
    }
  }
  // Several sources: the distance to the nearest one.
  const ShortestPaths multi = shortest_paths(n, {3, 17, 40}, graph);
  for (int j = 0; j < n; ++j) {
    const double want = std::min({D[3][j], D[17][j], D[40][j]});
    if (std::isinf(want))
      EXPECT_TRUE(std::isinf(multi.distance[j])) << j;
    else
      EXPECT_NEAR(want, multi.distance[j], 1e-9) << j;
  }
}

namespace {
// A w by h grid of vertices, two triangles per cell.
MatrixX3i grid(int w, int h) {
  MatrixX3i F(2 * (w - 1) * (h - 1), 3);
  int f = 0;
  for (int y = 0; y + 1 < h; ++y)
    for (int x = 0; x + 1 < w; ++x) {
      const int v = y * w + x;
      F.row(f++) << v, v + 1, v + w + 1;
      F.row(f++) << v, v + w + 1, v + w;
    }
  return F;
}
}  // namespace

TEST(VertexAdjacency, NeighboursAreTheEdgesOfTheFaces) {
  const int w = 9, h = 7, nv = w * h + 1;  // one isolated vertex at the end
  const MatrixX3i F = grid(w, h);
  const VertexAdjacency adj = vertex_adjacency(F, nv);
  ASSERT_EQ(adj.num_vertices(), nv);
  std::vector<std::set<int>> want(nv);
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) want[F(f, k)].insert(F(f, (k + 1) % 3)), want[F(f, (k + 1) % 3)].insert(F(f, k));
  for (int v = 0; v < nv; ++v) {
    const auto n = adj.neighbours(v);
    EXPECT_EQ(std::vector<int>(n.begin(), n.end()), std::vector<int>(want[v].begin(), want[v].end())) << v;
  }
  EXPECT_EQ(adj.neighbours(w + 1).size(), 6u);  // interior vertex of the grid
  EXPECT_TRUE(adj.neighbours(nv - 1).empty());
}

TEST(VertexAdjacency, KRingIsEveryVertexWithinKEdges) {
  const int w = 12, h = 10, nv = w * h;
  const MatrixX3i F = grid(w, h);
  // Brute force: hop distances by relaxing every edge until nothing changes.
  const std::vector<int> start = {5, 5, 37, -1, nv + 3};  // duplicates and out-of-range entries ignored
  std::vector<int> hops(nv, 1 << 20);
  hops[5] = hops[37] = 0;
  for (bool changed = true; changed;) {
    changed = false;
    for (int f = 0; f < F.rows(); ++f)
      for (int k = 0; k < 3; ++k)
        for (int m = 0; m < 3; ++m) {
          const int a = F(f, k), b = F(f, m);
          if (hops[a] + 1 < hops[b]) hops[b] = hops[a] + 1, changed = true;
        }
  }
  for (int k : {0, 1, 2, 5, 40}) {
    std::vector<int> want;
    for (int v = 0; v < nv; ++v)
      if (hops[v] <= k) want.push_back(v);
    EXPECT_EQ(k_ring(F, nv, start, k), want) << k;
  }
  EXPECT_EQ(k_ring(F, nv, start, -1), (std::vector<int>{5, 37}));
}
