// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/rig/medial_graph.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "chimera/core/geometry.hpp"

namespace chimera {

namespace {

using Vec3 = Eigen::Vector3d;

// Walks from end node `e` to the first node of degree != 2 among the live nodes; returns the
// branch nodes (end first, junction excluded) and its length, or an empty list for a path
// component (no junction).
std::pair<std::vector<int>, int> end_branch(const MedialGraph& g, const std::vector<bool>& dead,
                                            int e, double& length) {
  std::vector<int> nodes{e};
  length = 0.0;
  int prev = -1, cur = e;
  auto live_degree = [&](int i) {
    int d = 0;
    for (int n : g.adj[i]) d += dead[n] ? 0 : 1;
    return d;
  };
  for (;;) {
    int next = -1;
    for (int n : g.adj[cur])
      if (!dead[n] && n != prev) { next = n; break; }
    if (next < 0) return {{}, -1};
    length += (g.P.row(next) - g.P.row(cur)).norm();
    if (live_degree(next) != 2) {
      if (live_degree(next) == 1) return {{}, -1};  // the whole component is a path
      return {nodes, next};
    }
    nodes.push_back(next);
    prev = cur;
    cur = next;
    if (nodes.size() > g.adj.size()) return {{}, -1};  // a cycle: no end branch
  }
}

}  // namespace

MedialGraph medial_graph(const MatrixX3d& V, const MatrixX3i& F, const CurveSkeleton& cs,
                         const MedialGraphOptions& opts) {
  MedialGraph g;
  const Box box = bounding_box(V);
  g.height = std::max(box.size().y(), 1e-12);
  const int n0 = cs.num_nodes();

  // Radius: mean distance to the surface points that contracted onto the node, i.e. the size of
  // the cross-section the node stands for.
  std::vector<double> rad(n0, -1.0);
  for (int i = 0; i < n0; ++i) {
    if (i >= static_cast<int>(cs.vertices.size()) || cs.vertices[i].empty()) continue;
    double s = 0.0;
    for (int v : cs.vertices[i])
      if (v >= 0 && v < cs.surface.rows()) s += (cs.surface.row(v) - cs.P.row(i)).norm();
    rad[i] = s / static_cast<double>(cs.vertices[i].size());
  }

  // Unique undirected edges without loops.
  std::vector<std::pair<int, int>> edges;
  for (int e = 0; e < cs.E.rows(); ++e) {
    int a = cs.E(e, 0), b = cs.E(e, 1);
    if (a == b || a < 0 || b < 0 || a >= n0 || b >= n0) continue;
    edges.emplace_back(std::min(a, b), std::max(a, b));
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());

  std::vector<std::vector<int>> adj0(n0);
  for (auto [a, b] : edges) adj0[a].push_back(b), adj0[b].push_back(a);
  // Nodes without their own surface points (rare) borrow their neighbours' radius.
  for (int pass = 0; pass < 3; ++pass)
    for (int i = 0; i < n0; ++i)
      if (rad[i] < 0) {
        double s = 0;
        int k = 0;
        for (int n : adj0[i])
          if (rad[n] >= 0) s += rad[n], ++k;
        if (k) rad[i] = s / k;
      }
  for (double& r : rad)
    if (r < 0) r = 0.01 * g.height;

  // Subdivide long edges so that every joint can find a candidate near where it belongs.
  std::vector<Vec3> pts;
  std::vector<double> radii;
  for (int i = 0; i < n0; ++i) pts.push_back(cs.P.row(i).transpose()), radii.push_back(rad[i]);
  std::vector<std::pair<int, int>> sub_edges;
  const double max_edge = std::max(opts.max_edge * g.height, 1e-12);
  for (auto [a, b] : edges) {
    const double len = (cs.P.row(a) - cs.P.row(b)).norm();
    const int pieces = std::max(1, static_cast<int>(std::ceil(len / max_edge)));
    int prev = a;
    for (int k = 1; k < pieces; ++k) {
      const double t = static_cast<double>(k) / pieces;
      pts.push_back((1 - t) * cs.P.row(a).transpose() + t * cs.P.row(b).transpose());
      radii.push_back((1 - t) * rad[a] + t * rad[b]);
      const int id = static_cast<int>(pts.size()) - 1;
      sub_edges.emplace_back(prev, id);
      prev = id;
    }
    sub_edges.emplace_back(prev, b);
  }
  const int n = static_cast<int>(pts.size());
  g.P.resize(n, 3);
  g.radius.resize(n);
  for (int i = 0; i < n; ++i) g.P.row(i) = pts[i].transpose(), g.radius[i] = radii[i];
  g.adj.assign(n, {});
  for (auto [a, b] : sub_edges) g.adj[a].push_back(b), g.adj[b].push_back(a);

  // Prune short end branches (bumps, fingers, ears, toes), a few rounds so that a fork of two
  // stubs disappears whole; never the branches of a graph that is a single path.
  g.pruned.assign(n, false);
  for (int round = 0; round < 3; ++round) {
    std::vector<int> kill;
    for (int i = 0; i < n; ++i) {
      if (g.pruned[i]) continue;
      int d = 0;
      for (int m : g.adj[i]) d += g.pruned[m] ? 0 : 1;
      if (d != 1) continue;
      double len = 0;
      auto [nodes, junction] = end_branch(g, g.pruned, i, len);
      if (nodes.empty() || junction < 0) continue;
      const double limit = std::max(opts.min_branch * g.height, opts.min_branch_radius * g.radius[junction]);
      if (len < limit) kill.insert(kill.end(), nodes.begin(), nodes.end());
    }
    if (kill.empty()) break;
    for (int k : kill) g.pruned[k] = true;
  }
  return g;
}

}  // namespace chimera
