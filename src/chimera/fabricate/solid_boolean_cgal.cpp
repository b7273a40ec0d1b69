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
#include <CGAL/Surface_mesh.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "chimera/fabricate/solid_boolean.hpp"

namespace chimera {

namespace {
namespace PMP = CGAL::Polygon_mesh_processing;

template <class K>
CGAL::Surface_mesh<typename K::Point_3> to_sm(const Mesh& m) {
  using SM = CGAL::Surface_mesh<typename K::Point_3>;
  SM sm;
  std::vector<typename SM::Vertex_index> vs(m.V.rows());
  for (int i = 0; i < m.V.rows(); ++i) vs[i] = sm.add_vertex(typename K::Point_3(m.V(i, 0), m.V(i, 1), m.V(i, 2)));
  for (int f = 0; f < m.F.rows(); ++f)
    if (sm.add_face(vs[m.F(f, 0)], vs[m.F(f, 1)], vs[m.F(f, 2)]) == SM::null_face())
      throw std::runtime_error("operand is not a manifold surface");
  return sm;
}

template <class SM>
Mesh from_sm(SM& sm) {
  sm.collect_garbage();
  if (!CGAL::is_triangle_mesh(sm)) PMP::triangulate_faces(sm);
  Mesh out;
  out.V.resize(sm.number_of_vertices(), 3);
  for (auto v : sm.vertices()) {
    const auto& p = sm.point(v);
    out.V.row(v.idx()) << CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z());
  }
  out.F.resize(sm.number_of_faces(), 3);
  int f = 0;
  for (auto fd : sm.faces()) {
    int k = 0;
    for (auto v : vertices_around_face(sm.halfedge(fd), sm)) out.F(f, k++) = static_cast<int>(v.idx());
    ++f;
  }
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
