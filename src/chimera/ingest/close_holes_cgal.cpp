// SPDX-License-Identifier: GPL-3.0-or-later
// Hole filling with CGAL Polygon Mesh Processing; CGAL stays inside this translation unit.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/repair_self_intersections.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/Surface_mesh.h>

#include <array>
#include <iterator>
#include <vector>

#include "chimera/ingest/make_watertight.hpp"

namespace chimera {

namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using SurfaceMesh = CGAL::Surface_mesh<K::Point_3>;
namespace PMP = CGAL::Polygon_mesh_processing;
}  // namespace

HoleFilling fill_holes(const MatrixX3d& V, const MatrixX3i& F, bool fair, MatrixX3d& V_out, MatrixX3i& F_out) {
  HoleFilling r;
  std::vector<K::Point_3> points(V.rows());
  for (int i = 0; i < V.rows(); ++i) points[i] = K::Point_3(V(i, 0), V(i, 1), V(i, 2));
  std::vector<std::array<std::size_t, 3>> faces(F.rows());
  for (int f = 0; f < F.rows(); ++f) faces[f] = {std::size_t(F(f, 0)), std::size_t(F(f, 1)), std::size_t(F(f, 2))};
  // Orienting the soup also splits the vertices where the surface is not a manifold (three faces
  // on an edge, two cones at a vertex): a halfedge structure cannot hold those.
  const std::size_t n_in = points.size();
  PMP::orient_polygon_soup(points, faces);
  r.split_vertices = static_cast<int>(points.size() - n_in);

  SurfaceMesh sm;
  PMP::polygon_soup_to_polygon_mesh(points, faces, sm);

  std::vector<SurfaceMesh::Halfedge_index> cycles;
  PMP::extract_boundary_cycles(sm, std::back_inserter(cycles));
  for (auto h : cycles) {
    if (!is_border(h, sm)) continue;  // closed meanwhile by an earlier patch
    std::vector<SurfaceMesh::Face_index> patch_faces;
    std::vector<SurfaceMesh::Vertex_index> patch_vertices;
    if (fair)
      PMP::triangulate_refine_and_fair_hole(sm, h, std::back_inserter(patch_faces),
                                            std::back_inserter(patch_vertices));
    else
      PMP::triangulate_and_refine_hole(sm, h, std::back_inserter(patch_faces), std::back_inserter(patch_vertices));
    if (!patch_faces.empty()) ++r.holes_filled;
  }
  std::vector<SurfaceMesh::Halfedge_index> left;
  PMP::extract_boundary_cycles(sm, std::back_inserter(left));
  r.holes_unfilled = static_cast<int>(left.size());

  // Isolated input vertices (of dropped faces) are left out: only referenced ones are numbered.
  std::vector<int> index(sm.number_of_vertices(), -1);
  std::vector<SurfaceMesh::Vertex_index> order;
  F_out.resize(sm.number_of_faces(), 3);
  int f = 0;
  for (auto fd : sm.faces()) {
    int k = 0;
    for (auto v : vertices_around_face(sm.halfedge(fd), sm)) {
      int& i = index[v.idx()];
      if (i < 0) {
        i = static_cast<int>(order.size());
        order.push_back(v);
      }
      F_out(f, k++) = i;
    }
    ++f;
  }
  V_out.resize(order.size(), 3);
  for (size_t i = 0; i < order.size(); ++i) {
    const auto& p = sm.point(order[i]);
    V_out.row(i) << p.x(), p.y(), p.z();
  }
  return r;
}

int fill_flagged_holes(const MatrixX3d& V, const MatrixX3i& F, const std::vector<char>& hole_vertex, bool fair,
                       MatrixX3d& V_new, MatrixX3i& F_patch) {
  V_new.resize(0, 3);
  F_patch.resize(0, 3);
  SurfaceMesh sm;
  const int n = static_cast<int>(V.rows());
  for (int i = 0; i < n; ++i) sm.add_vertex(K::Point_3(V(i, 0), V(i, 1), V(i, 2)));
  for (int f = 0; f < F.rows(); ++f)
    if (sm.add_face(SurfaceMesh::Vertex_index(F(f, 0)), SurfaceMesh::Vertex_index(F(f, 1)),
                    SurfaceMesh::Vertex_index(F(f, 2))) == SurfaceMesh::null_face())
      return -1;
  std::vector<SurfaceMesh::Halfedge_index> cycles;
  PMP::extract_boundary_cycles(sm, std::back_inserter(cycles));
  std::vector<SurfaceMesh::Face_index> patch_faces;
  int filled = 0;
  try {
    for (auto h : cycles) {
      bool flagged = true;
      for (auto g : halfedges_around_face(h, sm)) {
        const int v = static_cast<int>(target(g, sm).idx());
        if (v >= n || !hole_vertex[v]) flagged = false;
      }
      if (!flagged) continue;
      const std::size_t before = patch_faces.size();
      std::vector<SurfaceMesh::Vertex_index> patch_vertices;
      if (fair)
        PMP::triangulate_refine_and_fair_hole(sm, h, std::back_inserter(patch_faces), std::back_inserter(patch_vertices));
      else
        PMP::triangulate_and_refine_hole(sm, h, std::back_inserter(patch_faces), std::back_inserter(patch_vertices));
      if (patch_faces.size() == before) return -1;
      ++filled;
    }
  } catch (const std::exception&) {
    return -1;
  }
  // Hole filling only adds vertices, so the input's keep their indices.
  V_new.resize(static_cast<int>(sm.number_of_vertices()) - n, 3);
  for (auto v : sm.vertices())
    if (static_cast<int>(v.idx()) >= n) {
      const auto& p = sm.point(v);
      V_new.row(v.idx() - n) << p.x(), p.y(), p.z();
    }
  F_patch.resize(patch_faces.size(), 3);
  for (size_t i = 0; i < patch_faces.size(); ++i) {
    int k = 0;
    for (auto v : vertices_around_face(sm.halfedge(patch_faces[i]), sm)) {
      if (k == 3) return -1;
      F_patch(i, k++) = static_cast<int>(v.idx());
    }
  }
  return filled;
}

bool remove_self_intersections_locally(MatrixX3d& V, MatrixX3i& F) {
  SurfaceMesh sm;
  std::vector<SurfaceMesh::Vertex_index> vs(V.rows());
  for (int i = 0; i < V.rows(); ++i) vs[i] = sm.add_vertex(K::Point_3(V(i, 0), V(i, 1), V(i, 2)));
  for (int f = 0; f < F.rows(); ++f)
    if (sm.add_face(vs[F(f, 0)], vs[F(f, 1)], vs[F(f, 2)]) == SurfaceMesh::null_face()) return false;
  try {
    // Experimental in CGAL 5.5: removes the faces around each intersection, grows the region
    // until a patch fits, and refills it (keeping the genus).
    PMP::experimental::remove_self_intersections(sm, PMP::parameters::preserve_genus(true));
  } catch (const std::exception&) {
    return false;
  }
  if (!CGAL::is_closed(sm) || PMP::does_self_intersect(sm)) return false;
  sm.collect_garbage();
  MatrixX3d V2(sm.number_of_vertices(), 3);
  for (auto v : sm.vertices()) {
    const auto& p = sm.point(v);
    V2.row(v.idx()) << p.x(), p.y(), p.z();
  }
  MatrixX3i F2(sm.number_of_faces(), 3);
  int f = 0;
  for (auto fd : sm.faces()) {
    int k = 0;
    for (auto v : vertices_around_face(sm.halfedge(fd), sm)) {
      if (k == 3) return false;
      F2(f, k++) = static_cast<int>(v.idx());
    }
    ++f;
  }
  V = std::move(V2);
  F = std::move(F2);
  return true;
}

}  // namespace chimera
