// SPDX-License-Identifier: GPL-3.0-or-later
// CGAL stays inside this translation unit (compile cost: see docs/DESIGN.md).
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>

#include <array>
#include <iterator>

#include "chimera/core/self_intersection.hpp"

namespace chimera {

namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;

// Stops the CGAL traversal once enough pairs are found.
struct LimitReached {};
struct LimitedOut {
  std::vector<std::pair<int, int>>* out;
  int limit;
  LimitedOut& operator*() { return *this; }
  LimitedOut& operator++() { return *this; }
  LimitedOut operator++(int) { return *this; }
  template <class FacePair>
  LimitedOut& operator=(const FacePair& p) {
    out->emplace_back(static_cast<int>(p.first.idx()), static_cast<int>(p.second.idx()));
    if (limit > 0 && static_cast<int>(out->size()) >= limit) throw LimitReached{};
    return *this;
  }
};
}  // namespace

std::vector<std::pair<int, int>> self_intersecting_faces(const MatrixX3d& V, const MatrixX3i& F, int limit) {
  std::vector<K::Point_3> points(V.rows());
  for (int i = 0; i < V.rows(); ++i) points[i] = K::Point_3(V(i, 0), V(i, 1), V(i, 2));
  std::vector<std::array<std::size_t, 3>> faces(F.rows());
  for (int f = 0; f < F.rows(); ++f) faces[f] = {std::size_t(F(f, 0)), std::size_t(F(f, 1)), std::size_t(F(f, 2))};
  // orient_polygon_soup splits non-manifold vertices so that the soup becomes a valid face graph;
  // faces keep their order, so Surface_mesh face i is input face i.
  namespace PMP = CGAL::Polygon_mesh_processing;
  PMP::orient_polygon_soup(points, faces);
  CGAL::Surface_mesh<K::Point_3> sm;
  PMP::polygon_soup_to_polygon_mesh(points, faces, sm);
  std::vector<std::pair<int, int>> out;
  try {
    PMP::self_intersections(sm, LimitedOut{&out, limit});
  } catch (const LimitReached&) {
  }
  return out;
}

}  // namespace chimera
