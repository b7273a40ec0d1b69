// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Closed, outward-oriented primitive solids for the joint mechanisms and cutters (their mass
// properties: core/mass_properties.hpp).
#include <Eigen/Core>

#include "chimera/core/mass_properties.hpp"
#include "chimera/core/mesh.hpp"

namespace chimera {

// Polyhedral approximations either inscribed in the ideal solid (every point within it: a ball
// that must not grow into its clearance) or circumscribed about it (containing it: a cavity that
// must not shrink into the clearance).
enum class Fit { Inscribed, Circumscribed };

// Icosphere: `subdivisions` 3 gives 1280 triangles.
Mesh sphere_solid(const Eigen::Vector3d& centre, double radius, int subdivisions, Fit fit);
// Cylinder from a to b with `sides` facets, the first at angle `phase` (radians) about the axis.
Mesh cylinder_solid(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius, int sides, Fit fit,
                   double phase = 0.0);
// Box with the given centre, orthonormal axes (columns of R) and half extents.
Mesh box_solid(const Eigen::Vector3d& centre, const Eigen::Matrix3d& R, const Eigen::Vector3d& half);

}  // namespace chimera
