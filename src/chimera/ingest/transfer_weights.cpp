// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/ingest/transfer_weights.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <unordered_map>

#include "chimera/core/closest_point_on_triangle.hpp"
#include "chimera/core/topology.hpp"
#include "chimera/core/union_find.hpp"

namespace chimera {

namespace {

// Barycentric coordinates of p projected onto the plane of (a, b, c), unclamped: they may be
// negative, which extrapolates attributes linearly beyond the triangle.
Eigen::Vector3d plane_barycentric(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                  const Eigen::Vector3d& c) {
  const Eigen::Vector3d v0 = b - a, v1 = c - a, v2 = p - a;
  const double d00 = v0.dot(v0), d01 = v0.dot(v1), d11 = v1.dot(v1), d20 = v2.dot(v0), d21 = v2.dot(v1);
  const double denom = d00 * d11 - d01 * d01;
  if (!(std::abs(denom) > 0)) return closest_point_on_triangle(p, a, b, c).barycentric;
  const double v = (d11 * d20 - d01 * d21) / denom, w = (d00 * d21 - d01 * d20) / denom;
  return {1 - v - w, v, w};
}

// Faces joined across every edge whose two corners index the same attribute entries on both
// sides: the UV islands of FTC, or the smoothing groups of FN. Returns #F chart ids.
std::vector<int> attribute_charts(const MatrixX3i& F, const MatrixX3i& FA) {
  std::unordered_map<std::uint64_t, std::vector<std::pair<int, int>>> edges;  // edge -> (face, corner)
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) edges[edge_key(F(f, k), F(f, (k + 1) % 3))].emplace_back(f, k);
  UnionFind uf(static_cast<int>(F.rows()));
  // The attribute index a face uses at vertex v.
  auto attr_at = [&](int f, int v) {
    for (int k = 0; k < 3; ++k)
      if (F(f, k) == v) return FA(f, k);
    return -1;
  };
  for (const auto& [k, uses] : edges) {
    if (uses.size() != 2) continue;
    const auto [f, c] = uses[0];
    const auto [g, d] = uses[1];
    (void)d;
    const int a = F(f, c), b = F(f, (c + 1) % 3);
    if (attr_at(f, a) == attr_at(g, a) && attr_at(f, b) == attr_at(g, b)) uf.unite(f, g);
  }
  std::vector<int> chart(F.rows());
  for (int f = 0; f < F.rows(); ++f) chart[f] = uf.find(f);
  return chart;
}

// Interpolates a corner-attribute table (values A, corner indices FA) of the source onto dst's
// corners, chart-consistently (see transfer_surface_attributes). Returns per-corner values of
// dst (3 #F rows, corner k of face f at 3f+k) that the caller deduplicates.
template <int Cols>
Eigen::Matrix<double, Eigen::Dynamic, Cols, Eigen::RowMajor> interpolate_corners(
    const Mesh& src, const Eigen::Matrix<double, Eigen::Dynamic, Cols, Eigen::RowMajor>& A, const MatrixX3i& FA,
    const std::vector<ClosestPointIndex::Hit>& centroid_hits, const std::vector<ClosestPointIndex::Hit>& vertex_hits,
    const Mesh& dst) {
  const std::vector<int> chart = attribute_charts(src.F, FA);
  Eigen::Matrix<double, Eigen::Dynamic, Cols, Eigen::RowMajor> out(3 * dst.F.rows(), Cols);
  for (int f = 0; f < dst.F.rows(); ++f) {
    const int s = centroid_hits[f].face;
    for (int k = 0; k < 3; ++k) {
      const int v = dst.F(f, k);
      const auto& h = vertex_hits[v];
      int face = h.face;
      Eigen::Vector3d b = h.barycentric;
      if (chart[face] != chart[s]) {
        face = s;
        b = plane_barycentric(dst.V.row(v).transpose(), src.V.row(src.F(s, 0)).transpose(),
                              src.V.row(src.F(s, 1)).transpose(), src.V.row(src.F(s, 2)).transpose());
      }
      out.row(3 * f + k) = b[0] * A.row(FA(face, 0)) + b[1] * A.row(FA(face, 1)) + b[2] * A.row(FA(face, 2));
    }
  }
  return out;
}

// Merges identical rows of per-corner values into a table plus #F by 3 indices.
template <class M>
void deduplicate_corners(const M& corners, M& values, MatrixX3i& index) {
  std::map<std::vector<double>, int> seen;
  std::vector<int> first;
  index.resize(corners.rows() / 3, 3);
  for (int i = 0; i < corners.rows(); ++i) {
    std::vector<double> key(corners.cols());
    for (int c = 0; c < corners.cols(); ++c) key[c] = corners(i, c);
    auto [it, inserted] = seen.emplace(std::move(key), static_cast<int>(first.size()));
    if (inserted) first.push_back(i);
    index(i / 3, i % 3) = it->second;
  }
  values.resize(first.size(), corners.cols());
  for (size_t i = 0; i < first.size(); ++i) values.row(i) = corners.row(first[i]);
}

}  // namespace

SkinWeights transfer_weights(const MatrixX3d& V_src, const MatrixX3i& F_src, const SkinWeights& W_src,
                             const MatrixX3d& V_dst, const TransferOptions& opts) {
  const ClosestPointIndex index(V_src, F_src);
  return transfer_weights(index, F_src, W_src, V_src, V_dst, opts);
}

SkinWeights transfer_weights(const ClosestPointIndex& index, const MatrixX3i& F_src, const SkinWeights& W_src,
                             const MatrixX3d& V_src, const MatrixX3d& V_dst, const TransferOptions& opts) {
  const int nj = static_cast<int>(W_src.cols());
  std::vector<Eigen::Triplet<double>> trip;
  std::vector<int> unweighted;
  std::unordered_map<int, double> row;
  for (int v = 0; v < V_dst.rows(); ++v) {
    const auto h = index.closest(V_dst.row(v).transpose());
    row.clear();
    if (h.face >= 0)
      for (int k = 0; k < 3; ++k) {
        if (h.barycentric[k] <= 0) continue;
        for (SkinWeights::InnerIterator it(W_src, F_src(h.face, k)); it; ++it)
          if (it.value() > 0) row[static_cast<int>(it.col())] += h.barycentric[k] * it.value();
      }
    double sum = 0;
    for (const auto& [j, w] : row) sum += w;
    double kept = 0;
    for (const auto& [j, w] : row)
      if (w > opts.prune_below * sum) kept += w;
    if (!(kept > 0)) {
      unweighted.push_back(v);
      continue;
    }
    for (const auto& [j, w] : row)
      if (w > opts.prune_below * sum) trip.emplace_back(v, j, w / kept);
  }
  // Rare: the closest triangle's corners have no weights. Take the nearest weighted vertex.
  if (!unweighted.empty()) {
    std::vector<int> weighted;
    for (int s = 0; s < W_src.outerSize(); ++s) {
      double sum = 0;
      for (SkinWeights::InnerIterator it(W_src, s); it; ++it) sum += std::max(0.0, it.value());
      if (sum > 0) weighted.push_back(s);
    }
    for (int v : unweighted) {
      int best = -1;
      double bd = std::numeric_limits<double>::infinity();
      for (int s : weighted) {
        const double d = (V_src.row(s) - V_dst.row(v)).squaredNorm();
        if (d < bd) bd = d, best = s;
      }
      if (best < 0) continue;  // the source has no weights at all: the row stays empty
      double sum = 0;
      for (SkinWeights::InnerIterator it(W_src, best); it; ++it) sum += std::max(0.0, it.value());
      for (SkinWeights::InnerIterator it(W_src, best); it; ++it)
        if (it.value() > 0) trip.emplace_back(v, static_cast<int>(it.col()), it.value() / sum);
    }
  }
  SkinWeights out(V_dst.rows(), nj);
  out.setFromTriplets(trip.begin(), trip.end());
  out.makeCompressed();
  return out;
}

void transfer_surface_attributes(const Mesh& src, const ClosestPointIndex& src_index, Mesh& dst) {
  dst.TC.resize(0, 2);
  dst.FTC.resize(0, 3);
  dst.N.resize(0, 3);
  dst.FN.resize(0, 3);
  dst.C.resize(0, 4);
  dst.FM.resize(0);
  if (dst.F.rows() == 0 || src_index.num_faces() == 0) return;

  std::vector<ClosestPointIndex::Hit> centroid_hits(dst.F.rows()), vertex_hits(dst.V.rows());
  for (int f = 0; f < dst.F.rows(); ++f) {
    const Eigen::Vector3d c =
        (dst.V.row(dst.F(f, 0)) + dst.V.row(dst.F(f, 1)) + dst.V.row(dst.F(f, 2))).transpose() / 3.0;
    centroid_hits[f] = src_index.closest(c);
  }
  for (int v = 0; v < dst.V.rows(); ++v) vertex_hits[v] = src_index.closest(dst.V.row(v).transpose());

  if (src.has_uv()) {
    const MatrixX2d corners = interpolate_corners<2>(src, src.TC, src.FTC, centroid_hits, vertex_hits, dst);
    deduplicate_corners(corners, dst.TC, dst.FTC);
  }
  if (src.has_normals()) {
    MatrixX3d corners = interpolate_corners<3>(src, src.N, src.FN, centroid_hits, vertex_hits, dst);
    const MatrixX3d fn = [&] {
      MatrixX3d n(dst.F.rows(), 3);
      for (int f = 0; f < dst.F.rows(); ++f) {
        const Eigen::Vector3d a = dst.V.row(dst.F(f, 0)), b = dst.V.row(dst.F(f, 1)), c = dst.V.row(dst.F(f, 2));
        n.row(f) = (b - a).cross(c - a).normalized().transpose();
      }
      return n;
    }();
    for (int i = 0; i < corners.rows(); ++i) {
      const double len = corners.row(i).norm();
      // Interpolating opposite normals can cancel out; the face's own normal is the safe fallback.
      if (len > 1e-8 && std::isfinite(len))
        corners.row(i) /= len;
      else
        corners.row(i) = fn.row(i / 3).allFinite() ? Eigen::RowVector3d(fn.row(i / 3)) : Eigen::RowVector3d(0, 1, 0);
    }
    deduplicate_corners(corners, dst.N, dst.FN);
  }
  if (src.C.rows() == src.V.rows() && src.C.rows() > 0) {
    dst.C.resize(dst.V.rows(), 4);
    for (int v = 0; v < dst.V.rows(); ++v) {
      const auto& h = vertex_hits[v];
      dst.C.row(v) = h.barycentric[0] * src.C.row(src.F(h.face, 0)) + h.barycentric[1] * src.C.row(src.F(h.face, 1)) +
                     h.barycentric[2] * src.C.row(src.F(h.face, 2));
    }
  }
  if (src.FM.size() == src.F.rows() && src.FM.size() > 0) {
    dst.FM.resize(dst.F.rows());
    for (int f = 0; f < dst.F.rows(); ++f) dst.FM[f] = src.FM[centroid_hits[f].face];
  }
}

}  // namespace chimera
