// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/core/point_index.hpp"

#include <limits>
#include <nanoflann.hpp>

namespace chimera {

struct PointIndex::Impl {
  using Matrix = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
  using Tree = nanoflann::KDTreeEigenMatrixAdaptor<Matrix, 3, nanoflann::metric_L2_Simple, true>;
  Matrix P;
  std::unique_ptr<Tree> tree;
  explicit Impl(const MatrixX3d& p) : P(p) {
    if (P.rows()) tree = std::make_unique<Tree>(3, std::cref(P), 16);
  }
};

PointIndex::PointIndex(const MatrixX3d& P) : impl_(std::make_unique<Impl>(P)) {}
PointIndex::~PointIndex() = default;
PointIndex::PointIndex(PointIndex&&) noexcept = default;
PointIndex& PointIndex::operator=(PointIndex&&) noexcept = default;

int PointIndex::size() const { return static_cast<int>(impl_->P.rows()); }

std::pair<int, double> PointIndex::nearest(const Eigen::Vector3d& q) const {
  if (!impl_->tree) return {-1, std::numeric_limits<double>::infinity()};
  Eigen::Index idx = -1;
  double d2 = 0;
  nanoflann::KNNResultSet<double, Eigen::Index> rs(1);
  rs.init(&idx, &d2);
  impl_->tree->index->findNeighbors(rs, q.data(), nanoflann::SearchParams());
  return {static_cast<int>(idx), d2};
}

std::vector<std::pair<int, double>> PointIndex::nearest_k(const Eigen::Vector3d& q, int k) const {
  std::vector<std::pair<int, double>> out;
  if (!impl_->tree || k <= 0) return out;
  k = std::min<int>(k, size());
  std::vector<Eigen::Index> idx(k);
  std::vector<double> d2(k);
  nanoflann::KNNResultSet<double, Eigen::Index> rs(k);
  rs.init(idx.data(), d2.data());
  impl_->tree->index->findNeighbors(rs, q.data(), nanoflann::SearchParams());
  for (size_t i = 0; i < rs.size(); ++i) out.emplace_back(static_cast<int>(idx[i]), d2[i]);
  return out;
}

}  // namespace chimera
