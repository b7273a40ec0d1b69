// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/ingest/blend_junction_weights.hpp"

#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_set>

#include "chimera/core/closest_point_on_triangle.hpp"
#include "chimera/core/geometry.hpp"
#include "chimera/core/shortest_paths.hpp"
#include "chimera/core/topology.hpp"
#include "chimera/core/vertex_adjacency.hpp"

namespace chimera {

namespace {

// L1 distance between rows a and b, walking both (their columns ascend) without allocating:
// called for every edge of the new surface.
double row_l1(const SkinWeights& W, int a, int b) {
  SkinWeights::InnerIterator i(W, a), j(W, b);
  double s = 0;
  while (i || j) {
    if (j && (!i || j.col() < i.col())) {
      s += std::abs(j.value());
      ++j;
    } else if (i && (!j || i.col() < j.col())) {
      s += std::abs(i.value());
      ++i;
    } else {
      s += std::abs(i.value() - j.value());
      ++i, ++j;
    }
  }
  return s;
}

// Source faces around each source vertex (compressed rows).
struct FacesAtVertex {
  std::vector<int> off, face;
};

FacesAtVertex faces_at_vertex(const MatrixX3i& F, int nv) {
  FacesAtVertex out;
  out.off.assign(nv + 1, 0);
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) ++out.off[F(f, k) + 1];
  for (int v = 0; v < nv; ++v) out.off[v + 1] += out.off[v];
  out.face.resize(out.off[nv]);
  std::vector<int> fill(out.off.begin(), out.off.end() - 1);
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) out.face[fill[F(f, k)]++] = f;
  return out;
}

// Whether source faces fa and fb are joined by a path of vertex-sharing faces that stays within
// distance R of `centre` (breadth-first over the faces that come that close).
bool same_sheet(const MatrixX3d& V, const MatrixX3i& F, const FacesAtVertex& inc, int fa, int fb,
                const Eigen::Vector3d& centre, double R) {
  if (fa == fb) return true;
  std::vector<int> frontier{fa};
  std::unordered_set<int> seen{fa};
  const double R2 = R * R;
  while (!frontier.empty()) {
    const int f = frontier.back();
    frontier.pop_back();
    for (int k = 0; k < 3; ++k) {
      const int v = F(f, k);
      for (int i = inc.off[v]; i < inc.off[v + 1]; ++i) {
        const int g = inc.face[i];
        if (g == fb) return true;
        if (!seen.insert(g).second) continue;
        const auto h = closest_point_on_triangle(centre, V.row(F(g, 0)).transpose(), V.row(F(g, 1)).transpose(),
                                                 V.row(F(g, 2)).transpose());
        if ((h.point - centre).squaredNorm() <= R2) frontier.push_back(g);
      }
    }
  }
  return false;
}

}  // namespace

std::vector<std::pair<int, int>> junction_edges(const ClosestPointIndex& index, const MatrixX3d& V_src,
                                                const MatrixX3i& F_src, const MatrixX3d& V_dst, const MatrixX3i& F_dst,
                                                const SkinWeights& W_dst, const JunctionBlendOptions& opts) {
  std::vector<std::pair<int, int>> out;
  const FacesAtVertex inc = faces_at_vertex(F_src, static_cast<int>(V_src.rows()));
  std::map<int, ClosestPointIndex::Hit> hits;
  auto hit = [&](int v) -> const ClosestPointIndex::Hit& {
    auto it = hits.find(v);
    if (it == hits.end()) it = hits.emplace(v, index.closest(V_dst.row(v).transpose())).first;
    return it->second;
  };
  const double gap = opts.gap * bounding_box(V_src).diagonal();
  std::unordered_set<std::uint64_t> done;
  for (int f = 0; f < F_dst.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = std::min(F_dst(f, k), F_dst(f, (k + 1) % 3)), b = std::max(F_dst(f, k), F_dst(f, (k + 1) % 3));
      if (!done.insert(edge_key(a, b)).second) continue;
      if (row_l1(W_dst, a, b) <= opts.weight_jump) continue;
      const auto &ha = hit(a), &hb = hit(b);
      if (ha.face < 0 || hb.face < 0) continue;
      // An end in a gap the repair filled (a wrap across the crotch) is no artist's surface.
      if (std::max(ha.squared_distance, hb.squared_distance) > gap * gap) {
        out.emplace_back(a, b);
        continue;
      }
      const double scale = std::max((V_dst.row(a) - V_dst.row(b)).norm(), (ha.point - hb.point).norm());
      const Eigen::Vector3d centre = 0.5 * (ha.point + hb.point);
      if (!same_sheet(V_src, F_src, inc, ha.face, hb.face, centre, opts.sheet_reach * std::max(scale, 1e-12)))
        out.emplace_back(a, b);
    }
  return out;
}

BlendedWeights blend_weights_around(const MatrixX3d& V, const MatrixX3i& F, const SkinWeights& W,
                                    const std::vector<int>& seeds, const JunctionBlendOptions& opts) {
  BlendedWeights out;
  out.weights = W;
  const int nv = static_cast<int>(V.rows());
  if (seeds.empty() || nv == 0) return out;
  const VertexAdjacency adj = vertex_adjacency(F, nv);

  // Step 2: the band, by distance along edges and by rings.
  const double radius = opts.radius * bounding_box(V).diagonal();
  const ShortestPaths sp = shortest_paths(nv, seeds, [&](int i, auto&& visit) {
    for (int j : adj.neighbours(i)) visit(j, (V.row(i) - V.row(j)).norm());
  });
  std::vector<char> in_band(nv, 0);
  for (int v = 0; v < nv; ++v) in_band[v] = sp.distance[v] <= radius;
  for (int v : k_ring(adj, seeds, opts.min_rings)) in_band[v] = 1;

  // Band components that touch a vertex outside the band are solved; the others keep their rows.
  std::vector<int> comp(nv, -1);
  std::vector<char> anchored;
  for (int s = 0; s < nv; ++s) {
    if (!in_band[s] || comp[s] >= 0) continue;
    const int c = static_cast<int>(anchored.size());
    anchored.push_back(0);
    std::vector<int> stack{s};
    comp[s] = c;
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      for (int j : adj.neighbours(i)) {
        if (!in_band[j]) {
          anchored[c] = 1;
        } else if (comp[j] < 0) {
          comp[j] = c;
          stack.push_back(j);
        }
      }
    }
  }
  std::vector<int> unknown, slot(nv, -1);
  for (int v = 0; v < nv; ++v)
    if (in_band[v] && anchored[comp[v]]) slot[v] = static_cast<int>(unknown.size()), unknown.push_back(v);
  if (unknown.empty()) return out;

  // Step 3: sum_j c_ij (x_i - x_j) = 0 over each band vertex's neighbours j, with c_ij = 1 / |e_ij|
  // (a resistor network: a short edge binds its ends, so a sliver cannot carry a weight jump);
  // the neighbours outside the band are the boundary values.
  const double floor_len = 1e-9 * std::max(radius, 1e-300);
  auto conductance = [&](int i, int j) { return 1.0 / std::max((V.row(i) - V.row(j)).norm(), floor_len); };
  std::map<int, int> column;  // joint -> column of the right-hand side
  for (int i : unknown)
    for (int j : adj.neighbours(i))
      if (slot[j] < 0)
        for (SkinWeights::InnerIterator it(W, j); it; ++it) column.emplace(static_cast<int>(it.col()), 0);
  std::vector<int> joint_of;
  for (auto& [j, c] : column) c = static_cast<int>(joint_of.size()), joint_of.push_back(j);
  const int nu = static_cast<int>(unknown.size());
  std::vector<Eigen::Triplet<double>> trip;
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(nu, static_cast<int>(joint_of.size()));
  for (int r = 0; r < nu; ++r) {
    const int i = unknown[r];
    double diag = 0;
    for (int j : adj.neighbours(i)) {
      const double c = conductance(i, j);
      diag += c;
      if (slot[j] >= 0) {
        trip.emplace_back(r, slot[j], -c);
      } else {
        for (SkinWeights::InnerIterator it(W, j); it; ++it) B(r, column[static_cast<int>(it.col())]) += c * it.value();
      }
    }
    trip.emplace_back(r, r, diag);
  }
  Eigen::SparseMatrix<double> A(nu, nu);
  A.setFromTriplets(trip.begin(), trip.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(A);
  if (solver.info() != Eigen::Success) return out;
  const Eigen::MatrixXd X = solver.solve(B);
  if (solver.info() != Eigen::Success || !X.allFinite()) return out;

  std::vector<Eigen::Triplet<double>> rows;
  for (int v = 0; v < nv; ++v) {
    if (slot[v] >= 0) {
      const int r = slot[v];
      double sum = 0;
      for (int c = 0; c < X.cols(); ++c)
        if (X(r, c) > opts.prune_below) sum += X(r, c);
      if (sum > 0) {
        for (int c = 0; c < X.cols(); ++c)
          if (X(r, c) > opts.prune_below) rows.emplace_back(v, joint_of[c], X(r, c) / sum);
        continue;
      }
    }
    for (SkinWeights::InnerIterator it(W, v); it; ++it) rows.emplace_back(v, static_cast<int>(it.col()), it.value());
  }
  out.weights = SkinWeights(W.rows(), W.cols());
  out.weights.setFromTriplets(rows.begin(), rows.end());
  out.weights.makeCompressed();
  out.blended_vertices = nu;
  return out;
}

BlendedWeights blend_junction_weights(const ClosestPointIndex& index, const MatrixX3d& V_src, const MatrixX3i& F_src,
                                      const MatrixX3d& V_dst, const MatrixX3i& F_dst, const SkinWeights& W_dst,
                                      const JunctionBlendOptions& opts) {
  const auto edges = junction_edges(index, V_src, F_src, V_dst, F_dst, W_dst, opts);
  std::vector<int> seeds;
  for (const auto& [a, b] : edges) seeds.push_back(a), seeds.push_back(b);
  std::sort(seeds.begin(), seeds.end());
  seeds.erase(std::unique(seeds.begin(), seeds.end()), seeds.end());
  BlendedWeights out = blend_weights_around(V_dst, F_dst, W_dst, seeds, opts);
  out.junction_edges = static_cast<int>(edges.size());
  return out;
}

}  // namespace chimera
