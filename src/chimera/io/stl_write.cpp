// SPDX-License-Identifier: GPL-3.0-or-later
// Binary STL: an 80-byte header, a triangle count, and per triangle a unit facet normal, three
// corners (32-bit floats, little endian) and a zero attribute word.
#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>

#include "chimera/core/file.hpp"
#include "chimera/io/formats.hpp"

namespace chimera::io {

namespace fs = std::filesystem;

namespace {

void put_float(std::string& s, float x) {
  static_assert(sizeof(float) == 4 && std::numeric_limits<float>::is_iec559);
  std::uint32_t u;
  std::memcpy(&u, &x, 4);
  for (int k = 0; k < 4; ++k) s.push_back(static_cast<char>((u >> (8 * k)) & 0xFF));
}

// Facet normal of the corners as they are stored (rounded to float), so that it agrees with what a
// slicer recomputes; slicers such as PrusaSlicer reject files whose normals are all zero.
Eigen::Vector3d facet_normal(const std::array<Eigen::Vector3f, 3>& p) {
  const Eigen::Vector3d a = p[0].cast<double>(), b = p[1].cast<double>(), c = p[2].cast<double>();
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const double len = n.norm();
  return len > 0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::Zero();
}

}  // namespace

Status write_stl(const RiggedModel& model, const fs::path& path) {
  const Mesh& m = model.mesh;
  if (m.num_faces() == 0) return bad_input(path.string(), "nothing to write: the model has no triangles");
  if (auto e = validate_mesh(m); !e.empty()) return bad_input(path.string(), e);
  const double fmax = std::numeric_limits<float>::max();
  if (m.V.cwiseAbs().maxCoeff() > fmax) return bad_input(path.string(), "vertex coordinates exceed the range of STL's 32-bit floats");
  // No triangle-count check: #F is an int, so it always fits STL's 32-bit unsigned count.
  static_assert(sizeof(int) <= sizeof(std::uint32_t));

  std::string s;
  s.reserve(84 + 50 * static_cast<size_t>(m.num_faces()));
  // A header starting with "solid" makes some readers take the file for ASCII STL.
  std::string header = "binary STL written by chimera";
  header.resize(80, ' ');
  s += header;
  const auto n = static_cast<std::uint32_t>(m.num_faces());
  for (int k = 0; k < 4; ++k) s.push_back(static_cast<char>((n >> (8 * k)) & 0xFF));
  for (int f = 0; f < m.num_faces(); ++f) {
    std::array<Eigen::Vector3f, 3> p;
    for (int c = 0; c < 3; ++c) p[c] = m.V.row(m.F(f, c)).transpose().cast<float>();
    const Eigen::Vector3d nrm = facet_normal(p);
    for (int k = 0; k < 3; ++k) put_float(s, static_cast<float>(nrm[k]));
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < 3; ++k) put_float(s, p[c][k]);
    s.push_back(0);
    s.push_back(0);
  }
  return write_file_atomic(path, s);
}

}  // namespace chimera::io
