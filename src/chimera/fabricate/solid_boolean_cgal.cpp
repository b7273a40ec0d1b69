// SPDX-License-Identifier: GPL-3.0-or-later
// Booleans by CGAL corefinement; CGAL stays inside this translation unit.
// GCC 12 reports a false -Wmaybe-uninitialized inside CGAL's self-intersection test with the exact
// kernel (an inlined lazy functor); it is CGAL's code, so it is silenced for this file only.
#if defined(__GNUC__) && !defined(__clang__)  // clang has no such warning group
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Polygon_mesh_processing/triangulate_faces.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "chimera/core/cgal/surface_mesh.hpp"
#include "chimera/fabricate/solid_boolean.hpp"

namespace chimera {

namespace {
namespace PMP = CGAL::Polygon_mesh_processing;

template <class K>
CGAL::Surface_mesh<typename K::Point_3> to_sm(const Mesh& m) {
  auto sm = cgal::to_surface_mesh<typename K::Point_3>(m.V, m.F);
  if (!sm) throw std::runtime_error("operand is not a manifold surface");
  return std::move(*sm);
}

template <class SM>
Mesh from_sm(SM& sm) {
  sm.collect_garbage();
  if (!CGAL::is_triangle_mesh(sm)) PMP::triangulate_faces(sm);
  Mesh out;
  cgal::from_surface_mesh(sm, out.V, out.F);  // all triangles now
  return out;
}

template <class K>
bool run(const Mesh& a, const Mesh& b, BooleanOp op, Mesh& out, std::string& why) {
  try {
    auto A = to_sm<K>(a);
    auto B = to_sm<K>(b);
    decltype(A) R;
    bool ok = false;
    switch (op) {
      case BooleanOp::Union: ok = PMP::corefine_and_compute_union(A, B, R); break;
      case BooleanOp::Intersection: ok = PMP::corefine_and_compute_intersection(A, B, R); break;
      case BooleanOp::Difference: ok = PMP::corefine_and_compute_difference(A, B, R); break;
    }
    if (!ok) {
      why = "the result is not a valid solid";
      return false;
    }
    out = from_sm(R);
    return true;
  } catch (const std::exception& e) {
    why = e.what();
    return false;
  }
}
}  // namespace

Result<Mesh> solid_boolean(const Mesh& a, const Mesh& b, BooleanOp op) {
  Mesh out;
  std::string why;
  if (a.F.rows() == 0 || b.F.rows() == 0) {
    if (op == BooleanOp::Union) return a.F.rows() ? a : b;
    if (op == BooleanOp::Difference) return a;
    return Mesh{};
  }
  // Corefinement's precondition; CGAL crashes rather than fails on operands that break it.
  if (!is_valid_solid(a, &why)) return internal_error("", "boolean operand A " + why);
  if (!is_valid_solid(b, &why)) return internal_error("", "boolean operand B " + why);
  if (!run<CGAL::Exact_predicates_exact_constructions_kernel>(a, b, op, out, why))
    return internal_error("", "boolean failed: " + why);
  // Rounding the exact result to doubles can make it touch itself; say so here, not in the next
  // operation.
  if (out.F.rows() > 0 && !is_valid_solid(out, &why)) return internal_error("", "boolean result " + why + " after rounding");
  return out;
}

bool is_valid_solid(const Mesh& m, std::string* why) {
  try {
    auto sm = to_sm<CGAL::Exact_predicates_inexact_constructions_kernel>(m);
    if (!CGAL::is_closed(sm)) {
      if (why) *why = "not closed";
      return false;
    }
    if (PMP::does_self_intersect(sm)) {
      if (why) *why = "intersects itself";
      return false;
    }
    if (!PMP::does_bound_a_volume(sm)) {
      if (why) *why = "bounds no volume";
      return false;
    }
    return true;
  } catch (const std::exception& e) {
    if (why) *why = e.what();
    return false;
  }
}

}  // namespace chimera
