// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/fabricate/solid_primitives.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <map>
#include <vector>

namespace chimera {

namespace {
Mesh to_mesh(const std::vector<Eigen::Vector3d>& P, const std::vector<Eigen::Vector3i>& T) {
  Mesh m;
  m.V.resize(P.size(), 3);
  for (size_t i = 0; i < P.size(); ++i) m.V.row(i) = P[i].transpose();
  m.F.resize(T.size(), 3);
  for (size_t i = 0; i < T.size(); ++i) m.F.row(i) = T[i].transpose();
  return m;
}
}  // namespace

Mesh sphere_solid(const Eigen::Vector3d& centre, double radius, int subdivisions, Fit fit) {
  const double t = (1 + std::sqrt(5.0)) / 2;
  std::vector<Eigen::Vector3d> P = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                                    {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (auto& p : P) p.normalize();
  std::vector<Eigen::Vector3i> T = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                    {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                    {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                    {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<int, int>, int> mid;
    auto m = [&](int a, int b) {
      auto k = std::minmax(a, b);
      auto it = mid.find(k);
      if (it != mid.end()) return it->second;
      P.push_back((P[a] + P[b]).normalized());
      return mid[k] = static_cast<int>(P.size()) - 1;
    };
    std::vector<Eigen::Vector3i> T2;
    for (auto& f : T) {
      const int a = m(f[0], f[1]), b = m(f[1], f[2]), c = m(f[2], f[0]);
      T2.push_back({f[0], a, c});
      T2.push_back({f[1], b, a});
      T2.push_back({f[2], c, b});
      T2.push_back({a, b, c});
    }
    T = std::move(T2);
  }
  double scale = radius;
  if (fit == Fit::Circumscribed) {
    // The facet planes nearest the centre must lie at the radius.
    double dmin = 1.0;
    for (auto& f : T) {
      const Eigen::Vector3d n = (P[f[1]] - P[f[0]]).cross(P[f[2]] - P[f[0]]).normalized();
      dmin = std::min(dmin, std::abs(n.dot(P[f[0]])));
    }
    scale = radius / dmin;
  }
  for (auto& p : P) p = centre + scale * p;
  return to_mesh(P, T);
}

Mesh cylinder_solid(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius, int sides, Fit fit,
                   double phase) {
  const Eigen::Vector3d ax = (b - a).normalized();
  const Eigen::Vector3d u = ax.unitOrthogonal(), v = ax.cross(u);
  const double r = fit == Fit::Circumscribed ? radius / std::cos(M_PI / sides) : radius;
  std::vector<Eigen::Vector3d> P;
  std::vector<Eigen::Vector3i> T;
  for (int e = 0; e < 2; ++e)
    for (int i = 0; i < sides; ++i) {
      const double t = phase + 2 * M_PI * i / sides;
      P.push_back((e ? b : a) + r * (std::cos(t) * u + std::sin(t) * v));
    }
  P.push_back(a);
  P.push_back(b);
  const int ca = 2 * sides, cb = 2 * sides + 1;
  for (int i = 0; i < sides; ++i) {
    const int i1 = (i + 1) % sides;
    // u, v, ax right-handed: counter-clockwise around ax, so the side quad (i, i1, top) faces out.
    T.push_back({i, i1, sides + i1});
    T.push_back({i, sides + i1, sides + i});
    T.push_back({ca, i1, i});
    T.push_back({cb, sides + i, sides + i1});
  }
  return to_mesh(P, T);
}

Mesh box_solid(const Eigen::Vector3d& centre, const Eigen::Matrix3d& R, const Eigen::Vector3d& half) {
  std::vector<Eigen::Vector3d> P;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d s((i & 1) ? 1 : -1, (i & 2) ? 1 : -1, (i & 4) ? 1 : -1);
    P.push_back(centre + R * s.cwiseProduct(half));
  }
  std::vector<Eigen::Vector3i> T = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                                    {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  if (R.determinant() < 0)
    for (auto& t : T) std::swap(t[1], t[2]);
  return to_mesh(P, T);
}

}  // namespace chimera
