// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Nearest-neighbour queries over a fixed point set (a k-d tree from nanoflann).
#include <Eigen/Core>
#include <memory>
#include <vector>

#include "chimera/core/mesh.hpp"

namespace chimera {

class PointIndex {
 public:
  explicit PointIndex(const MatrixX3d& P);  // #P by 3; the index keeps its own copy
  ~PointIndex();
  PointIndex(PointIndex&&) noexcept;
  PointIndex& operator=(PointIndex&&) noexcept;

  // Index of the point nearest to q and the squared distance to it; (-1, inf) when empty.
  std::pair<int, double> nearest(const Eigen::Vector3d& q) const;
  // The k nearest points, nearest first.
  std::vector<std::pair<int, double>> nearest_k(const Eigen::Vector3d& q, int k) const;
  int size() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace chimera
