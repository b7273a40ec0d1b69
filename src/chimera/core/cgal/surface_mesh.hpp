// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Private bridge between chimera's Eigen tables and CGAL::Surface_mesh (CGAL 5.5, Surface_mesh
// package). Include it only from the *_cgal.cpp translation units, so that CGAL's headers stay in
// few translation units (they dominate the build's compile time); nothing outside src/ sees it.
#include <CGAL/Surface_mesh.h>
#include <CGAL/number_utils.h>

#include <array>
#include <cstddef>
#include <optional>
#include <vector>

#include "chimera/core/mesh.hpp"

namespace chimera::cgal {

// The mesh V (#V by 3), F (#F by 3, indices in 0..#V-1: precondition) as a Surface_mesh whose
// vertex i is row i of V and face f row f of F. None when Surface_mesh refuses a face (F is not an
// oriented 2-manifold); then *bad_face, when given, is the first face refused.
template <class Point>
std::optional<CGAL::Surface_mesh<Point>> to_surface_mesh(const MatrixX3d& V, const MatrixX3i& F,
                                                         int* bad_face = nullptr) {
  using SM = CGAL::Surface_mesh<Point>;
  SM sm;
  std::vector<typename SM::Vertex_index> vs(V.rows());
  for (int i = 0; i < V.rows(); ++i) vs[i] = sm.add_vertex(Point(V(i, 0), V(i, 1), V(i, 2)));
  for (int f = 0; f < F.rows(); ++f)
    if (sm.add_face(vs[F(f, 0)], vs[F(f, 1)], vs[F(f, 2)]) == SM::null_face()) {
      if (bad_face) *bad_face = f;
      return std::nullopt;
    }
  return sm;
}

// The mesh as CGAL's polygon soup: points[i] is row i of V, faces[f] row f of F.
template <class Point>
void to_polygon_soup(const MatrixX3d& V, const MatrixX3i& F, std::vector<Point>& points,
                     std::vector<std::array<std::size_t, 3>>& faces) {
  points.resize(V.rows());
  for (int i = 0; i < V.rows(); ++i) points[i] = Point(V(i, 0), V(i, 1), V(i, 2));
  faces.resize(F.rows());
  for (int f = 0; f < F.rows(); ++f) faces[f] = {std::size_t(F(f, 0)), std::size_t(F(f, 1)), std::size_t(F(f, 2))};
}

// The tables of sm after removing its deleted elements (collect_garbage): V is #V by 3 in vertex
// index order (coordinates rounded to double), F is #F by 3. False, with V and F unspecified, when
// a face is not a triangle.
template <class SM>
bool from_surface_mesh(SM& sm, MatrixX3d& V, MatrixX3i& F) {
  sm.collect_garbage();
  V.resize(sm.number_of_vertices(), 3);
  for (auto v : sm.vertices()) {
    const auto& p = sm.point(v);
    V.row(v.idx()) << CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z());
  }
  F.resize(sm.number_of_faces(), 3);
  int f = 0;
  for (auto fd : sm.faces()) {
    int k = 0;
    for (auto v : vertices_around_face(sm.halfedge(fd), sm)) {
      if (k == 3) return false;
      F(f, k++) = static_cast<int>(v.idx());
    }
    if (k != 3) return false;
    ++f;
  }
  return true;
}

}  // namespace chimera::cgal
