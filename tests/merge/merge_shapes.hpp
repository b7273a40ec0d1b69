// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Synthetic open tubes for the merge tests and benchmark.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

#include "chimera/core/mesh.hpp"

namespace chimera::test {

struct Tube {
  Mesh mesh;
  std::vector<int> loop;  // the open ring, in increasing angle (the mesh is on its right)
};

// A tube along -z from its open ring at z = 0 down to a fan cap at z = -length, outward oriented.
// Ring vertex i sits at angle 2 pi i / k + phase and radius profile(angle).
inline Tube make_tube(int k, int rings, double length, const std::function<double(double)>& profile,
                      double phase = 0.0) {
  Tube t;
  const int nv = k * (rings + 1) + 1;
  t.mesh.V.resize(nv, 3);
  for (int r = 0; r <= rings; ++r)
    for (int i = 0; i < k; ++i) {
      const double a = 2 * M_PI * i / k + phase, rho = profile(a);
      t.mesh.V.row(r * k + i) << rho * std::cos(a), rho * std::sin(a), -length * r / rings;
    }
  const int centre = nv - 1;
  t.mesh.V.row(centre) << 0, 0, -length;
  std::vector<Eigen::Vector3i> F;
  for (int r = 0; r < rings; ++r)
    for (int i = 0; i < k; ++i) {
      const int a = r * k + i, b = r * k + (i + 1) % k, c = (r + 1) * k + (i + 1) % k, d = (r + 1) * k + i;
      F.emplace_back(a, d, c);
      F.emplace_back(a, c, b);
    }
  for (int i = 0; i < k; ++i) F.emplace_back(rings * k + i, centre, rings * k + (i + 1) % k);
  t.mesh.F.resize(F.size(), 3);
  for (size_t f = 0; f < F.size(); ++f) t.mesh.F.row(f) = F[f].transpose();
  for (int i = 0; i < k; ++i) t.loop.push_back(i);
  return t;
}

inline Tube round_tube(int k, int rings, double length, double radius = 1.0, double phase = 0.0) {
  return make_tube(k, rings, length, [radius](double) { return radius; }, phase);
}

// Rings spaced like the ring edges, so the side triangles are close to isosceles right ones, as
// on a typical character mesh (0 rings: choose so).
inline int isotropic_rings(int k, double length, double radius) {
  return std::max(1, static_cast<int>(std::lround(length / (2 * M_PI * radius / k))));
}
inline Tube iso_tube(int k, double length, double radius = 1.0, double phase = 0.0) {
  return round_tube(k, isotropic_rings(k, length, radius), length, radius, phase);
}

// x -> R x + t on every vertex.
inline void transform(Mesh& m, const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  for (int v = 0; v < m.num_vertices(); ++v) m.V.row(v) = (R * m.V.row(v).transpose() + t).transpose();
}

// Turns a tube upside down (opening towards -z) and lifts its opening to height z.
inline void face_down(Mesh& m, double z) {
  transform(m, Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix(), Eigen::Vector3d(0, 0, z));
}

}  // namespace chimera::test
