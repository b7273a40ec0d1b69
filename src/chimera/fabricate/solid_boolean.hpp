// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Exact booleans of closed triangle meshes (CGAL corefinement; CGAL stays in the _cgal.cpp).
#include <string>

#include "chimera/core/mesh.hpp"
#include "chimera/core/status.hpp"

namespace chimera {

enum class BooleanOp { Union, Intersection, Difference };  // difference: a minus b

// a and b: closed, outward-oriented, not self-intersecting (only V and F are read). The result is
// closed and outward-oriented, possibly empty (intersection of disjoint solids) or of several
// components. Corefinement runs with exact constructions (CGAL 5.5's inexact-constructions path
// crashed on the coplanar faces that cuts and joint parts share); output points are rounded to
// doubles.
Result<Mesh> solid_boolean(const Mesh& a, const Mesh& b, BooleanOp op);

// True when CGAL sees a closed surface that bounds a volume and does not intersect itself.
bool is_valid_solid(const Mesh& m, std::string* why = nullptr);

}  // namespace chimera
