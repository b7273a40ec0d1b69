// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/core/convex_polygon.hpp"
#include "chimera/core/point_segment_distance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace chimera {

namespace {

// Twice the signed area of (o, a, b): positive when b is left of o -> a.
double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}


}  // namespace

// Andrew 1979: lower hull left to right, then upper hull right to left.
std::vector<Eigen::Vector2d> convex_hull_2d(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() != b.x() ? a.x() < b.x() : a.y() < b.y();
  });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  std::vector<Eigen::Vector2d> h(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

double signed_distance_to_convex_polygon(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  if (poly.empty()) return -std::numeric_limits<double>::infinity();
  bool inside = poly.size() >= 3;
  double dist = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d& a = poly[i];
    const Eigen::Vector2d& b = poly[(i + 1) % poly.size()];
    if (cross(a, b, p) < 0) inside = false;
    dist = std::min(dist, point_segment_distance(p, a, b));
  }
  return inside ? dist : -dist;
}

}  // namespace chimera
