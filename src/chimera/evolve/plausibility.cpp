// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/evolve/plausibility.hpp"

#include <algorithm>
#include <cmath>

#include "chimera/core/geometry.hpp"

namespace chimera {

Plausibility plausibility(const RiggedModel& m, const PlausibilityOptions& opts) {
  Plausibility p;
  const MatrixX3d& V = m.mesh.V;
  if (V.rows() == 0 || m.mesh.F.rows() == 0) return p;
  const Box box = bounding_box(V);
  const double height = box.size().y(), diag = box.diagonal();
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  for (int v = 0; v < V.rows(); ++v)
    if (V(v, 1) <= box.min.y() + opts.contact_band * height) {
      lo = lo.cwiseMin(Eigen::Vector2d(V(v, 0), V(v, 2)));
      hi = hi.cwiseMax(Eigen::Vector2d(V(v, 0), V(v, 2)));
    }
  const Eigen::Vector3d com = volume_centroid(V, m.mesh.F);
  const Eigen::Vector2d c(com.x(), com.z());
  const Eigen::Vector2d out = (lo - c).cwiseMax(c - hi).cwiseMax(Eigen::Vector2d::Zero());
  p.balance = std::clamp(1.0 - out.norm() / (opts.balance_falloff * diag), 0.0, 1.0);

  double core = 0, largest = 0;
  std::vector<double> area(m.meta.parts.size(), 0.0);
  for (size_t i = 0; i < m.meta.parts.size(); ++i) {
    for (int f : m.meta.parts[i].faces) {
      if (f < 0 || f >= m.mesh.num_faces()) continue;
      const Eigen::Vector3d a = V.row(m.mesh.F(f, 0)), b = V.row(m.mesh.F(f, 1)), d = V.row(m.mesh.F(f, 2));
      area[i] += 0.5 * (b - a).cross(d - a).norm();
    }
    const std::string& l = m.meta.parts[i].label;
    if (l == "hips" || l == "torso")
      core += area[i];
    else
      largest = std::max(largest, area[i]);
  }
  if (core <= 0) {
    p.proportion = 0.5;  // nothing to compare against: neither rewarded nor ruled out
  } else {
    const double r = largest / core;
    p.proportion = std::clamp((opts.ratio_bad - r) / (opts.ratio_bad - opts.ratio_ok), 0.0, 1.0);
  }
  p.score = 0.5 * (p.balance + p.proportion);
  return p;
}

}  // namespace chimera
