// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/core/closest_point_index.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "chimera/core/closest_point_on_triangle.hpp"

namespace chimera {

namespace {

constexpr int kLeafSize = 4;

double box_squared_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  return (lo - p).cwiseMax(p - hi).cwiseMax(0.0).squaredNorm();
}

}  // namespace

ClosestPointIndex::ClosestPointIndex(const MatrixX3d& V, const MatrixX3i& F) : V_(V), F_(F) {
  order_.resize(F_.rows());
  std::iota(order_.begin(), order_.end(), 0);
  if (F_.rows() > 0) {
    nodes_.reserve(2 * F_.rows() / kLeafSize + 2);
    build(0, static_cast<int>(F_.rows()));
  }
}

int ClosestPointIndex::build(int begin, int end) {
  const int id = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  Eigen::Vector3d clo = lo, chi = hi;  // bounds of the face centroids, to choose the split axis
  for (int i = begin; i < end; ++i) {
    const int f = order_[i];
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d p = V_.row(F_(f, k));
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
      c += p / 3.0;
    }
    clo = clo.cwiseMin(c);
    chi = chi.cwiseMax(c);
  }
  nodes_[id].lo = lo;
  nodes_[id].hi = hi;
  if (end - begin <= kLeafSize) {
    nodes_[id].begin = begin;
    nodes_[id].end = end;
    return id;
  }
  int axis = 0;
  (chi - clo).maxCoeff(&axis);
  const int mid = (begin + end) / 2;
  auto centroid = [&](int f) { return V_(F_(f, 0), axis) + V_(F_(f, 1), axis) + V_(F_(f, 2), axis); };
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                   [&](int a, int b) { return centroid(a) < centroid(b); });
  const int left = build(begin, mid);
  const int right = build(mid, end);
  nodes_[id].left = left;
  nodes_[id].right = right;
  return id;
}

ClosestPointIndex::Hit ClosestPointIndex::closest(const Eigen::Vector3d& p) const {
  Hit best;
  best.squared_distance = std::numeric_limits<double>::infinity();
  if (nodes_.empty()) return best;
  // Depth-first, nearer child first, pruning boxes farther than the best hit so far (a box at
  // exactly that distance is still opened: it may hold a lower-numbered face at the same distance).
  std::vector<int> stack{0};
  stack.reserve(64);
  while (!stack.empty()) {
    const Node& n = nodes_[stack.back()];
    stack.pop_back();
    if (box_squared_distance(p, n.lo, n.hi) > best.squared_distance) continue;
    if (n.left < 0) {
      for (int i = n.begin; i < n.end; ++i) {
        const int f = order_[i];
        const TrianglePoint t = closest_point_on_triangle(p, V_.row(F_(f, 0)), V_.row(F_(f, 1)), V_.row(F_(f, 2)));
        const double d = (t.point - p).squaredNorm();
        if (d < best.squared_distance || (d == best.squared_distance && f < best.face))
          best = Hit{f, t.point, t.barycentric, d};
      }
      continue;
    }
    const double dl = box_squared_distance(p, nodes_[n.left].lo, nodes_[n.left].hi);
    const double dr = box_squared_distance(p, nodes_[n.right].lo, nodes_[n.right].hi);
    if (dl < dr) {
      stack.push_back(n.right);
      stack.push_back(n.left);
    } else {
      stack.push_back(n.left);
      stack.push_back(n.right);
    }
  }
  return best;
}

double ClosestPointIndex::distance(const Eigen::Vector3d& p) const { return std::sqrt(closest(p).squared_distance); }

}  // namespace chimera
