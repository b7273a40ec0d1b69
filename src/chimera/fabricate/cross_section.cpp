// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/fabricate/cross_section.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "chimera/core/topology.hpp"
#include "chimera/core/point_segment_distance.hpp"

namespace chimera {

CrossSection cross_section(const MatrixX3d& V, const MatrixX3i& F, const Eigen::Vector3d& point,
                           const Eigen::Vector3d& normal) {
  CrossSection out;
  const Eigen::Vector3d n = normal.normalized();
  Eigen::Vector3d u = n.unitOrthogonal(), v = n.cross(u);
  Eigen::VectorXd d(V.rows());
  for (int i = 0; i < V.rows(); ++i) d(i) = (V.row(i).transpose() - point).dot(n);
  auto above = [&](int i) { return d(i) >= 0; };
  // Each crossing face gives one segment between two crossed edges; going from the edge where
  // the surface enters the lower side keeps loops consistently oriented.
  std::unordered_map<std::uint64_t, std::uint64_t> next;
  std::unordered_map<std::uint64_t, Eigen::Vector3d> where;
  auto crossing = [&](int a, int b) {
    const std::uint64_t k = edge_key(a, b);
    if (!where.count(k)) {
      const double t = d(a) / (d(a) - d(b));
      where[k] = V.row(a).transpose() + t * (V.row(b) - V.row(a)).transpose();
    }
    return k;
  };
  for (int f = 0; f < F.rows(); ++f) {
    std::uint64_t ks[2];
    int m = 0;
    for (int e = 0; e < 3; ++e) {
      const int a = F(f, e), b = F(f, (e + 1) % 3);
      if (above(a) != above(b)) {
        // Order: the edge going from above to below first.
        if (m < 2) ks[above(a) ? 0 : 1] = crossing(a, b);
        ++m;
      }
    }
    if (m == 2) next[ks[0]] = ks[1];
  }
  double best = std::numeric_limits<double>::infinity();
  const Eigen::Vector2d p2((point).dot(u), point.dot(v));
  while (!next.empty()) {
    std::vector<std::uint64_t> chain;
    std::uint64_t start = next.begin()->first, k = start;
    bool closed = false;
    while (true) {
      chain.push_back(k);
      auto it = next.find(k);
      if (it == next.end()) break;
      const std::uint64_t nk = it->second;
      next.erase(it);
      if (nk == start) {
        closed = true;
        break;
      }
      k = nk;
    }
    if (!closed || chain.size() < 3) continue;
    std::vector<Eigen::Vector2d> q;
    for (auto c : chain) q.emplace_back(where[c].dot(u), where[c].dot(v));
    bool inside = false;
    double area = 0;
    Eigen::Vector2d cen = Eigen::Vector2d::Zero();
    for (size_t i = 0, j = q.size() - 1; i < q.size(); j = i++) {
      if ((q[i].y() > p2.y()) != (q[j].y() > p2.y()) &&
          p2.x() < (q[j].x() - q[i].x()) * (p2.y() - q[i].y()) / (q[j].y() - q[i].y()) + q[i].x())
        inside = !inside;
      const double cr = q[j].x() * q[i].y() - q[i].x() * q[j].y();
      area += cr;
      cen += cr * (q[i] + q[j]);
    }
    if (!inside || std::abs(area) < 1e-300) continue;
    cen /= 3 * area;
    area = std::abs(area) / 2;
    if (area >= best) continue;
    best = area;
    out.found = true;
    out.area = area;
    out.loop.clear();
    for (auto c : chain) out.loop.push_back(where[c]);
    const double off = point.dot(n);
    out.centroid = cen.x() * u + cen.y() * v + off * n;
    double r = std::numeric_limits<double>::infinity();
    for (size_t i = 0, j = q.size() - 1; i < q.size(); j = i++) r = std::min(r, point_segment_distance(cen, q[j], q[i]));
    out.inradius = r;
  }
  return out;
}

}  // namespace chimera
