// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/ingest/bridge_shells.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <limits>
#include <sstream>

#include "chimera/core/closest_point_index.hpp"
#include "chimera/core/face_subsets.hpp"
#include "chimera/core/geometry.hpp"
#include "chimera/ingest/make_watertight.hpp"

namespace chimera {

void hexagonal_prism(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius, MatrixX3d& V, MatrixX3i& F) {
  const Eigen::Vector3d axis = (b - a).normalized();
  const Eigen::Vector3d u = axis.unitOrthogonal(), v = axis.cross(u);
  Solid s;
  s.V.resize(14, 3);
  for (int i = 0; i < 6; ++i) {
    const double t = 2.0 * 3.14159265358979323846 * i / 6.0;
    const Eigen::Vector3d d = radius * (std::cos(t) * u + std::sin(t) * v);
    s.V.row(i) = (a + d).transpose();
    s.V.row(6 + i) = (b + d).transpose();
  }
  s.V.row(12) = a.transpose();
  s.V.row(13) = b.transpose();
  s.F.resize(24, 3);
  for (int i = 0; i < 6; ++i) {
    const int j = (i + 1) % 6;
    s.F.row(4 * i + 0) << i, j, 6 + j;
    s.F.row(4 * i + 1) << i, 6 + j, 6 + i;
    s.F.row(4 * i + 2) << 12, j, i;
    s.F.row(4 * i + 3) << 13, 6 + i, 6 + j;
  }
  if (signed_volume(s.V, s.F) < 0) s.F.col(1).swap(s.F.col(2));
  V = std::move(s.V);
  F = std::move(s.F);
}

Result<BridgedShells> bridge_shells(const MatrixX3d& V, const MatrixX3i& F, double max_gap, double min_radius) {
  BridgedShells out;
  auto shells = component_faces(F, static_cast<int>(V.rows()));
  if (shells.size() < 2) return out;
  std::vector<double> area(shells.size());
  for (size_t c = 0; c < shells.size(); ++c) area[c] = surface_area(V, select_faces(F, shells[c]));
  const size_t main = std::max_element(area.begin(), area.end()) - area.begin();
  std::vector<int> connected = shells[main];
  std::vector<char> done(shells.size(), 0);
  done[main] = 1;
  auto solid = [&](const std::vector<int>& faces) {
    FaceSubset c = compact_faces(V, F, faces);
    return Solid{std::move(c.V), std::move(c.F)};
  };
  std::vector<Solid> operands{solid(shells[main])};
  std::vector<double> gaps;
  for (size_t round = 1; round < shells.size(); ++round) {
    const ClosestPointIndex index(V, select_faces(F, connected));
    double best = std::numeric_limits<double>::infinity();
    size_t best_shell = 0;
    Eigen::Vector3d from = Eigen::Vector3d::Zero(), to = Eigen::Vector3d::Zero();
    for (size_t c = 0; c < shells.size(); ++c) {
      if (done[c]) continue;
      std::vector<char> seen(V.rows(), 0);
      for (int f : shells[c])
        for (int k = 0; k < 3; ++k) {
          const int v = F(f, k);
          if (seen[v]) continue;
          seen[v] = 1;
          const auto h = index.closest(V.row(v).transpose());
          if (h.squared_distance < best) {
            best = h.squared_distance;
            best_shell = c;
            from = V.row(v).transpose();
            to = h.point;
          }
        }
    }
    const double gap = std::sqrt(best);
    if (gap > max_gap) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "a part stays %.3g away from the rest (more than %.3g)", gap, max_gap);
      return bad_input("", buf);
    }
    // The prism reaches a radius into both shells so that the union overlaps them robustly.
    const double radius = std::max(min_radius, 1.5 * gap);
    Eigen::Vector3d dir = to - from;
    if (dir.norm() < 1e-3 * radius) {
      const int f = shells[best_shell][0];
      dir = face_normals(V, select_faces(F, {f})).row(0).transpose();
    }
    dir.normalize();
    operands.push_back(solid(shells[best_shell]));
    Solid p;
    hexagonal_prism(from - radius * dir, to + radius * dir, radius, p.V, p.F);
    operands.push_back(std::move(p));
    gaps.push_back(gap);
    done[best_shell] = 1;
    connected.insert(connected.end(), shells[best_shell].begin(), shells[best_shell].end());
  }
  std::string why;
  if (!union_of_solids(operands, out.V, out.F, &why)) return bad_input("", "bridging the separate parts failed: " + why);
  std::ostringstream s;
  s << "bridged " << gaps.size() << (gaps.size() == 1 ? " separate part" : " separate parts")
    << " to the rest across gaps of";
  for (double g : gaps) s << " " << std::setprecision(3) << g;
  out.note = s.str();
  out.gaps = std::move(gaps);
  out.bridges = static_cast<int>(out.gaps.size());
  return out;
}

}  // namespace chimera
