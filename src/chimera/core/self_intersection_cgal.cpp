// SPDX-License-Identifier: GPL-3.0-or-later
// CGAL stays inside this translation unit (compile cost: see docs/DESIGN.md).
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/box_intersection_d.h>

#include <algorithm>
#include <array>
#include <iterator>

#include "chimera/core/self_intersection.hpp"
#include "chimera/core/topology.hpp"

namespace chimera {

namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using SM = CGAL::Surface_mesh<K::Point_3>;
namespace PMP = CGAL::Polygon_mesh_processing;

// Stops the CGAL traversal once enough pairs are found.
struct LimitReached {};
struct LimitedOut {
  std::vector<std::pair<int, int>>* out;
  int limit;
  const std::vector<char>* keep = nullptr;  // only pairs with a face marked here
  LimitedOut& operator*() { return *this; }
  LimitedOut& operator++() { return *this; }
  LimitedOut& operator++(int) { return *this; }
  template <class FacePair>
  LimitedOut& operator=(const FacePair& p) {
    const int a = static_cast<int>(p.first.idx()), b = static_cast<int>(p.second.idx());
    if (keep && !(*keep)[a] && !(*keep)[b]) return *this;
    out->emplace_back(a, b);
    if (limit > 0 && static_cast<int>(out->size()) >= limit) throw LimitReached{};
    return *this;
  }
};

// Whether polygon_soup_to_polygon_mesh accepts the soup as it is: no degenerate faces, edges used
// at most twice and then in opposite directions, one fan per vertex. (CGAL's own
// is_polygon_soup_a_polygon_mesh answers the same but cost as much as the whole test on 50k faces.)
bool is_face_graph(const MatrixX3d& V, const MatrixX3i& F) {
  for (int f = 0; f < F.rows(); ++f)
    if (F(f, 0) == F(f, 1) || F(f, 1) == F(f, 2) || F(f, 0) == F(f, 2)) return false;
  const TopologyReport t = analyze_topology(F, static_cast<int>(V.rows()));
  return t.nonmanifold_edges == 0 && t.nonmanifold_vertices == 0 && t.inconsistent_edges == 0;
}

// The soup as a Surface_mesh whose face i is input face i.
SM to_surface_mesh(const MatrixX3d& V, const MatrixX3i& F) {
  std::vector<K::Point_3> points(V.rows());
  for (int i = 0; i < V.rows(); ++i) points[i] = K::Point_3(V(i, 0), V(i, 1), V(i, 2));
  std::vector<std::array<std::size_t, 3>> faces(F.rows());
  for (int f = 0; f < F.rows(); ++f) faces[f] = {std::size_t(F(f, 0)), std::size_t(F(f, 1)), std::size_t(F(f, 2))};
  // orient_polygon_soup splits non-manifold vertices so that the soup becomes a valid face graph;
  // faces keep their order, so Surface_mesh face i is input face i. A soup that is a valid mesh
  // already (every closed repository surface) skips it.
  if (!is_face_graph(V, F)) PMP::orient_polygon_soup(points, faces);
  SM sm;
  PMP::polygon_soup_to_polygon_mesh(points, faces, sm);
  return sm;
}

}  // namespace

std::vector<std::pair<int, int>> self_intersecting_faces(const MatrixX3d& V, const MatrixX3i& F, int limit) {
  const SM sm = to_surface_mesh(V, F);
  std::vector<std::pair<int, int>> out;
  try {
    PMP::self_intersections(sm, LimitedOut{&out, limit});
  } catch (const LimitReached&) {
  }
  return out;
}

std::vector<std::pair<int, int>> self_intersecting_faces(const MatrixX3d& V, const MatrixX3i& F,
                                                         const std::vector<int>& faces, int limit) {
  std::vector<std::pair<int, int>> out;
  std::vector<char> edited(F.rows(), 0);
  for (int f : faces)
    if (f >= 0 && f < F.rows()) edited[f] = 1;
  if (std::find(edited.begin(), edited.end(), 1) == edited.end()) return out;
  // Faces that can meet an edited one: their bounding boxes overlap. CGAL's test over these
  // (with the whole mesh's adjacency, so that shared edges and vertices are not intersections),
  // keeping the pairs that involve an edited face.
  using Box = CGAL::Box_intersection_d::Box_with_info_d<double, 3, int>;
  auto box_of = [&](int f) {
    const Eigen::RowVector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    const Eigen::RowVector3d lo = a.cwiseMin(b).cwiseMin(c), hi = a.cwiseMax(b).cwiseMax(c);
    return Box(CGAL::Bbox_3(lo.x(), lo.y(), lo.z(), hi.x(), hi.y(), hi.z()), f);
  };
  std::vector<Box> mine, all;
  for (int f = 0; f < F.rows(); ++f) {
    all.push_back(box_of(f));
    if (edited[f]) mine.push_back(all.back());
  }
  std::vector<char> near = edited;
  CGAL::box_intersection_d(mine.begin(), mine.end(), all.begin(), all.end(),
                           [&](const Box& a, const Box& b) { near[a.info()] = near[b.info()] = 1; });
  const SM sm = to_surface_mesh(V, F);
  std::vector<SM::Face_index> range;
  for (int f = 0; f < F.rows(); ++f)
    if (near[f]) range.push_back(SM::Face_index(f));
  try {
    PMP::self_intersections(range, sm, LimitedOut{&out, limit, &edited});
  } catch (const LimitReached&) {
  }
  return out;
}

std::optional<std::pair<int, int>> first_intersection_between(const Mesh& A, const std::vector<int>& faces_a,
                                                              const Mesh& B, const std::vector<int>& faces_b) {
  using Box = CGAL::Box_intersection_d::Box_with_info_d<double, 3, int>;
  auto boxes = [](const Mesh& m, const std::vector<int>& faces) {
    std::vector<Box> out;
    out.reserve(faces.size());
    for (int f : faces) {
      if (f < 0 || f >= m.F.rows()) continue;
      const Eigen::RowVector3d p = m.V.row(m.F(f, 0)), q = m.V.row(m.F(f, 1)), r = m.V.row(m.F(f, 2));
      const Eigen::RowVector3d lo = p.cwiseMin(q).cwiseMin(r), hi = p.cwiseMax(q).cwiseMax(r);
      out.emplace_back(CGAL::Bbox_3(lo.x(), lo.y(), lo.z(), hi.x(), hi.y(), hi.z()), f);
    }
    return out;
  };
  std::vector<Box> ba = boxes(A, faces_a), bb = boxes(B, faces_b);
  auto triangle = [](const Mesh& m, int f) {
    auto p = [&](int k) { return K::Point_3(m.V(m.F(f, k), 0), m.V(m.F(f, k), 1), m.V(m.F(f, k), 2)); };
    return K::Triangle_3(p(0), p(1), p(2));
  };
  struct Found {
    std::pair<int, int> pair;
  };
  try {
    CGAL::box_intersection_d(ba.begin(), ba.end(), bb.begin(), bb.end(), [&](const Box& x, const Box& y) {
      const K::Triangle_3 ta = triangle(A, x.info()), tb = triangle(B, y.info());
      if (ta.is_degenerate() || tb.is_degenerate()) return;
      if (CGAL::do_intersect(ta, tb)) throw Found{{x.info(), y.info()}};
    });
  } catch (const Found& found) {
    return found.pair;
  }
  return std::nullopt;
}

}  // namespace chimera
