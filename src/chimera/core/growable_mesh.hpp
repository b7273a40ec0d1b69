// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// A Mesh unpacked into growable arrays (positions and corner tables as std::vector), so that a
// local remesher's splits can append vertices and faces in O(1); stored back into a Mesh when done.
#include <Eigen/Core>
#include <array>
#include <vector>

#include "chimera/core/mesh.hpp"

namespace chimera {

struct GrowableMesh {
  using Tri = std::array<int, 3>;
  std::vector<Eigen::Vector3d> V;
  std::vector<Tri> F, FTC, FN;
  std::vector<Eigen::Vector2d> TC;
  std::vector<Eigen::Vector3d> N;
  std::vector<Eigen::Vector4d> C;
  std::vector<int> FM;

  // Copies every table of m (#V by 3 V, #F by 3 F, and the corner tables it has).
  explicit GrowableMesh(const Mesh& m);
  // Writes every table back into m (resized); corner tables only where there are any.
  void store(Mesh& m) const;
};

}  // namespace chimera
