// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Independent checks of printed pieces for the fabricate tests (header-only): watertightness
// (welded edges each shared by exactly two faces, used once in each direction), volume and centre
// of mass by the divergence theorem, and whether a point lies inside the convex hull of others.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "chimera/core/mesh.hpp"

namespace chimera::test_checks {

// Empty when closed and consistently oriented with positive volume; otherwise the problem.
inline std::string watertight_problem(const Mesh& m) {
  std::map<std::tuple<double, double, double>, int> weld;
  std::vector<int> id(m.V.rows());
  for (int i = 0; i < m.V.rows(); ++i) id[i] = weld.emplace(std::make_tuple(m.V(i, 0), m.V(i, 1), m.V(i, 2)), static_cast<int>(weld.size())).first->second;
  std::map<std::pair<int, int>, int> directed;
  for (int f = 0; f < m.F.rows(); ++f)
    for (int e = 0; e < 3; ++e) {
      const int a = id[m.F(f, e)], b = id[m.F(f, (e + 1) % 3)];
      if (a == b) return "degenerate face " + std::to_string(f);
      ++directed[{a, b}];
    }
  for (const auto& [e, n] : directed) {
    if (n != 1) return "edge used twice in one direction (orientation or non-manifold)";
    auto it = directed.find({e.second, e.first});
    if (it == directed.end()) return "boundary edge";
  }
  double vol = 0;
  for (int f = 0; f < m.F.rows(); ++f)
    vol += Eigen::Vector3d(m.V.row(m.F(f, 0))).dot(Eigen::Vector3d(m.V.row(m.F(f, 1))).cross(Eigen::Vector3d(m.V.row(m.F(f, 2))))) / 6;
  if (!(vol > 0)) return "volume not positive";
  return "";
}

inline std::pair<double, Eigen::Vector3d> volume_and_centroid(const Mesh& m) {
  double vol = 0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  for (int f = 0; f < m.F.rows(); ++f) {
    const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    const double v = a.dot(b.cross(c)) / 6;
    vol += v;
    first += v * (a + b + c) / 4;
  }
  return {vol, first / vol};
}

// Distance by which p lies inside the convex hull of pts (2D), negative outside: the smallest,
// over all directions, of how far the hull extends beyond p (sampled every half degree).
inline double hull_depth(const std::vector<Eigen::Vector2d>& pts, const Eigen::Vector2d& p) {
  double depth = 1e300;
  for (int k = 0; k < 720; ++k) {
    const double t = M_PI * k / 360;
    const Eigen::Vector2d d(std::cos(t), std::sin(t));
    double ext = -1e300;
    for (const auto& q : pts) ext = std::max(ext, (q - p).dot(d));
    depth = std::min(depth, ext);
  }
  return depth;
}

}  // namespace chimera::test_checks
