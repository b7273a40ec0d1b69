// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Independent checks of printed pieces for the fabricate tests (header-only): watertightness
// (welded edges each shared by exactly two faces, used once in each direction), volume and centre
// of mass by the divergence theorem, and whether a point lies inside the convex hull of others.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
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

// A binary STL (our writer's format) as triangles with unwelded corners: #F*3 by 3 vertices.
inline Mesh read_binary_stl(const std::filesystem::path& p) {
  Mesh m;
  std::ifstream s(p, std::ios::binary);
  char head[80];
  std::uint32_t n = 0;
  s.read(head, 80);
  s.read(reinterpret_cast<char*>(&n), 4);
  if (!s) return m;
  m.V.resize(3 * static_cast<Eigen::Index>(n), 3);
  m.F.resize(n, 3);
  for (std::uint32_t t = 0; t < n && s; ++t) {
    float d[12];
    char attr[2];
    s.read(reinterpret_cast<char*>(d), 48);
    s.read(attr, 2);
    for (int c = 0; c < 3; ++c) {
      m.V.row(3 * t + c) = Eigen::Vector3d(d[3 + 3 * c], d[4 + 3 * c], d[5 + 3 * c]).transpose();
      m.F(t, c) = static_cast<int>(3 * t + c);
    }
  }
  if (!s) return Mesh{};
  return m;
}

// Slices `file` with PrusaSlicer (supports on: printed in place the torso rests on its joints)
// and returns the number of layers in the G-code, -1 when the slicer fails.
inline int prusa_layers(const std::filesystem::path& file, const std::filesystem::path& gcode) {
  std::filesystem::remove(gcode);
  const std::string cmd = "prusa-slicer --loglevel=1 --support-material --layer-height 0.2 --first-layer-height 0.2 "
                          "--export-gcode --center 100,100 --output '" + gcode.string() + "' '" + file.string() +
                          "' >/dev/null 2>&1";
  if (std::system(cmd.c_str()) != 0) return -1;
  std::ifstream gc(gcode);
  std::string line;
  int layers = 0;
  while (std::getline(gc, line))
    if (line.rfind(";LAYER_CHANGE", 0) == 0) ++layers;
  return layers;
}

}  // namespace chimera::test_checks
