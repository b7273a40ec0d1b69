// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/merge/warp_loop.hpp"

#include <algorithm>
#include <cmath>
#include <queue>

namespace chimera {
namespace {

using Vec3 = Eigen::Vector3d;

struct Polyline {
  const MatrixX3d& P;
  std::vector<double> cum;  // cum[i]: arc length from P(0) to P(i); cum[n]: the whole loop
  explicit Polyline(const MatrixX3d& points) : P(points), cum(points.rows() + 1, 0.0) {
    const int n = static_cast<int>(P.rows());
    for (int i = 0; i < n; ++i) cum[i + 1] = cum[i] + (P.row((i + 1) % n) - P.row(i)).norm();
  }
  double length() const { return cum.back(); }
  // The point at fraction s of the arc length (s wraps), running forwards or backwards.
  Vec3 at(double s, bool reverse) const {
    const int n = static_cast<int>(P.rows());
    s -= std::floor(s);
    if (reverse) s = 1.0 - s;
    const double x = s * length();
    int i = static_cast<int>(std::upper_bound(cum.begin(), cum.end(), x) - cum.begin()) - 1;
    i = std::clamp(i, 0, n - 1);
    const double seg = cum[i + 1] - cum[i];
    const double t = seg > 0 ? (x - cum[i]) / seg : 0.0;
    return (1 - t) * P.row(i).transpose() + t * P.row((i + 1) % n).transpose();
  }
};

std::vector<double> arc_fractions(const MatrixX3d& Q) {
  const Polyline q(Q);
  std::vector<double> s(Q.rows(), 0.0);
  for (int i = 0; i < Q.rows(); ++i) s[i] = q.length() > 0 ? q.cum[i] / q.length() : 0.0;
  return s;
}

}  // namespace

MatrixX3d corresponding_points(const MatrixX3d& Q, const MatrixX3d& P) {
  MatrixX3d out = MatrixX3d::Zero(Q.rows(), 3);
  if (Q.rows() == 0 || P.rows() == 0) return out;
  const Polyline p(P);
  const std::vector<double> s = arc_fractions(Q);
  const int samples = 4 * static_cast<int>(std::max(P.rows(), Q.rows()));
  auto cost = [&](double o, bool reverse) {
    double c = 0.0;
    for (int i = 0; i < Q.rows(); ++i) c += (p.at(s[i] + o, reverse) - Q.row(i).transpose()).squaredNorm();
    return c;
  };
  double best = std::numeric_limits<double>::infinity(), best_o = 0.0;
  bool best_reverse = true;
  for (bool reverse : {true, false})
    for (int k = 0; k < samples; ++k) {
      const double o = static_cast<double>(k) / samples;
      const double c = cost(o, reverse);
      if (c < best) {
        best = c;
        best_o = o;
        best_reverse = reverse;
      }
    }
  for (int i = 0; i < Q.rows(); ++i) out.row(i) = p.at(s[i] + best_o, best_reverse).transpose();
  return out;
}

LoopWarp warp_loop(const MatrixX3d& V, const MatrixX3i& F, const std::vector<int>& loop, const MatrixX3d& main_points,
                   const Eigen::Vector3d& offset, double mean_edge_length, const LoopWarpOptions& opts) {
  LoopWarp out;
  const int nv = static_cast<int>(V.rows()), k = static_cast<int>(loop.size());
  if (k < 3 || main_points.rows() < 3 || !(mean_edge_length > 0)) return out;
  MatrixX3d Q(k, 3);
  for (int i = 0; i < k; ++i) Q.row(i) = V.row(loop[i]);
  const MatrixX3d C = corresponding_points(Q, main_points);
  MatrixX3d d(k, 3);
  for (int i = 0; i < k; ++i) {
    out.max_band = std::max(out.max_band, (C.row(i) - Q.row(i)).norm() / mean_edge_length);
    d.row(i) = C.row(i) + offset.transpose() - Q.row(i);
    out.max_displacement = std::max(out.max_displacement, d.row(i).norm());
  }
  if (out.max_band < opts.min_band || !(out.max_displacement > 0)) return out;
  const double radius = opts.falloff * out.max_displacement;

  std::vector<std::vector<int>> nbr(nv);
  for (int f = 0; f < F.rows(); ++f)
    for (int c = 0; c < 3; ++c) {
      nbr[F(f, c)].push_back(F(f, (c + 1) % 3));
      nbr[F(f, (c + 1) % 3)].push_back(F(f, c));
    }
  for (auto& n : nbr) {
    std::sort(n.begin(), n.end());
    n.erase(std::unique(n.begin(), n.end()), n.end());
  }
  // Geodesic (edge-path) distance from the loop and the loop vertex it comes from.
  std::vector<double> dist(nv, std::numeric_limits<double>::infinity());
  std::vector<int> source(nv, -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
  for (int i = 0; i < k; ++i) {
    dist[loop[i]] = 0.0;
    source[loop[i]] = i;
    heap.emplace(0.0, loop[i]);
  }
  while (!heap.empty()) {
    const auto [dv, v] = heap.top();
    heap.pop();
    if (dv > dist[v]) continue;
    for (int u : nbr[v]) {
      const double du = dv + (V.row(u) - V.row(v)).norm();
      if (du < dist[u] && du < radius) {
        dist[u] = du;
        source[u] = source[v];
        heap.emplace(du, u);
      }
    }
  }
  std::vector<int> index(nv, -1);
  std::vector<char> fixed;
  for (int v = 0; v < nv; ++v)
    if (source[v] >= 0) {
      index[v] = static_cast<int>(out.moved.size());
      out.moved.push_back(v);
      fixed.push_back(dist[v] == 0.0);
    }
  const int nm = static_cast<int>(out.moved.size());
  MatrixX3d D(nm, 3), next(nm, 3);
  for (int r = 0; r < nm; ++r) {
    const double t = dist[out.moved[r]] / radius;
    D.row(r) = (1 - t) * (1 - t) * (1 + 2 * t) * d.row(source[out.moved[r]]);
  }
  // The nearest-source field has creases where the source changes; a few Jacobi passes with the
  // loop fixed and zero beyond the radius smooth them out.
  for (int it = 0; it < opts.smoothing_iterations; ++it) {
    for (int r = 0; r < nm; ++r) {
      const int v = out.moved[r];
      if (fixed[r] || nbr[v].empty()) {
        next.row(r) = D.row(r);
        continue;
      }
      Vec3 sum = Vec3::Zero();
      for (int u : nbr[v])
        if (index[u] >= 0) sum += D.row(index[u]).transpose();
      next.row(r) = (sum / static_cast<double>(nbr[v].size())).transpose();
    }
    D.swap(next);
  }
  out.displacement = std::move(D);
  out.applied = true;
  return out;
}

}  // namespace chimera
