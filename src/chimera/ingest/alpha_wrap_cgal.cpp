// SPDX-License-Identifier: GPL-3.0-or-later
// Solid remeshing by CGAL 3D alpha wrapping, and isotropic remeshing of its result; CGAL stays
// inside this translation unit.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/alpha_wrap_3.h>

#include <array>
#include <vector>

#include "chimera/ingest/make_watertight.hpp"

namespace chimera {

namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using SurfaceMesh = CGAL::Surface_mesh<K::Point_3>;
namespace PMP = CGAL::Polygon_mesh_processing;

SurfaceMesh to_surface_mesh(const MatrixX3d& V, const MatrixX3i& F) {
  SurfaceMesh sm;
  std::vector<SurfaceMesh::Vertex_index> vs(V.rows());
  for (int i = 0; i < V.rows(); ++i) vs[i] = sm.add_vertex(K::Point_3(V(i, 0), V(i, 1), V(i, 2)));
  for (int f = 0; f < F.rows(); ++f)
    if (sm.add_face(vs[F(f, 0)], vs[F(f, 1)], vs[F(f, 2)]) == SurfaceMesh::null_face())
      throw std::runtime_error("remeshing needs a manifold surface");
  return sm;
}

void from_surface_mesh(SurfaceMesh& sm, MatrixX3d& V, MatrixX3i& F) {
  sm.collect_garbage();
  V.resize(sm.number_of_vertices(), 3);
  for (auto v : sm.vertices()) {
    const auto& p = sm.point(v);
    V.row(v.idx()) << p.x(), p.y(), p.z();
  }
  F.resize(sm.number_of_faces(), 3);
  int f = 0;
  for (auto fd : sm.faces()) {
    int k = 0;
    for (auto v : vertices_around_face(sm.halfedge(fd), sm))
      if (k < 3) F(f, k++) = static_cast<int>(v.idx());
    ++f;
  }
}
}  // namespace

void alpha_wrap(const MatrixX3d& V, const MatrixX3i& F, double alpha, double offset, MatrixX3d& V_out,
                MatrixX3i& F_out) {
  std::vector<K::Point_3> points(V.rows());
  for (int i = 0; i < V.rows(); ++i) points[i] = K::Point_3(V(i, 0), V(i, 1), V(i, 2));
  std::vector<std::array<std::size_t, 3>> faces(F.rows());
  for (int f = 0; f < F.rows(); ++f) faces[f] = {std::size_t(F(f, 0)), std::size_t(F(f, 1)), std::size_t(F(f, 2))};
  SurfaceMesh wrap;
  CGAL::alpha_wrap_3(points, faces, alpha, offset, wrap);
  from_surface_mesh(wrap, V_out, F_out);
}

void remesh_isotropic(MatrixX3d& V, MatrixX3i& F, double target_edge, int iterations) {
  SurfaceMesh sm = to_surface_mesh(V, F);
  PMP::isotropic_remeshing(faces(sm), target_edge, sm, PMP::parameters::number_of_iterations(iterations));
  from_surface_mesh(sm, V, F);
}

}  // namespace chimera
