// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Volume and centre of mass of the solid a closed triangle mesh bounds (uniform density).
// Source: the divergence theorem over the signed tetrahedra (origin, a, b, c) of the faces; e.g.
// C. Zhang and T. Chen, "Efficient Feature Extraction for 2D/3D Objects in Mesh Representation",
// ICIP 2001, section 2 (volume), and its first moments for the centroid.
#include <Eigen/Core>

#include "chimera/core/mesh.hpp"

namespace chimera {

struct MassProperties {
  double volume = 0.0;                                 // signed; positive for outward meshes
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  // of the enclosed solid
};

// V is #V by 3, F is #F by 3, a closed mesh for a meaningful answer. The volume is the sum of the
// tetrahedra at the origin (for an open mesh it depends on where the origin is, as it always
// has); the centroid is summed about the mean vertex, which keeps it well conditioned far from
// the origin, and is that mean vertex when the volume is zero (an empty mesh: the origin).
MassProperties mass_properties(const MatrixX3d& V, const MatrixX3i& F);

// The two parts of mass_properties on their own.
double signed_volume(const MatrixX3d& V, const MatrixX3i& F);
Eigen::Vector3d volume_centroid(const MatrixX3d& V, const MatrixX3i& F);

}  // namespace chimera
