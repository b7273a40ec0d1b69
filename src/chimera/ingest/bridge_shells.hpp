// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// A step of make_watertight: shells that the union left apart (parts modelled with a small gap
// between them, as armour over a body) joined by thin prisms across the narrowest gap, nearest
// shell first, and everything united (union_of_solids).
#include <string>
#include <vector>

#include "chimera/core/mesh.hpp"
#include "chimera/core/status.hpp"

namespace chimera {

struct BridgedShells {
  MatrixX3d V;               // the united surface; empty when there was one shell (nothing to do)
  MatrixX3i F;
  int bridges = 0;           // prisms added
  std::vector<double> gaps;  // the gap each prism spans, model units
  std::string note;          // "bridged 2 separate parts to the rest across gaps of 0.01 0.02"
};

// A closed hexagonal prism around the segment a-b, outward oriented (#V 14, #F 24).
void hexagonal_prism(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius, MatrixX3d& V, MatrixX3i& F);

// V, F: closed, outward-oriented shells (#V by 3, #F by 3). The prism radius is at least
// min_radius and 1.5 times its gap, so that the union overlaps both shells robustly. Errors
// (BadInput, no file): a gap wider than max_gap (then the caller wraps instead), or the union.
Result<BridgedShells> bridge_shells(const MatrixX3d& V, const MatrixX3i& F, double max_gap, double min_radius);

}  // namespace chimera
