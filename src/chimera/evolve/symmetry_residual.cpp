// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/evolve/symmetry_residual.hpp"

#include <cmath>

#include "chimera/core/geometry.hpp"
#include "chimera/core/point_index.hpp"

namespace chimera {

double symmetry_residual(const MatrixX3d& V) {
  if (V.rows() == 0) return 0.0;
  const double diag = bounding_box(V).diagonal();
  if (diag <= 0) return 0.0;
  const PointIndex index(V);
  double sum = 0;
  for (int v = 0; v < V.rows(); ++v) {
    const Eigen::Vector3d q(-V(v, 0), V(v, 1), V(v, 2));
    sum += index.nearest(q).second;
  }
  return std::sqrt(sum / V.rows()) / diag;
}

}  // namespace chimera
