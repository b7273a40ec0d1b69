// SPDX-License-Identifier: GPL-3.0-or-later
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Count_stop_predicate.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Edge_length_cost.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Midpoint_placement.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>
#include <CGAL/subdivision_method_3.h>

#include <string>

#include "remesh.hpp"

namespace chimera::bench {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using SurfaceMesh = CGAL::Surface_mesh<Kernel::Point_3>;

Result<SurfaceMesh> to_cgal(const Mesh& m) {
  SurfaceMesh sm;
  std::vector<SurfaceMesh::Vertex_index> vid(m.V.rows());
  for (int i = 0; i < m.V.rows(); ++i) vid[i] = sm.add_vertex(Kernel::Point_3(m.V(i, 0), m.V(i, 1), m.V(i, 2)));
  for (int f = 0; f < m.F.rows(); ++f)
    if (sm.add_face(vid[m.F(f, 0)], vid[m.F(f, 1)], vid[m.F(f, 2)]) == SurfaceMesh::null_face())
      return bad_input("", "mesh is not an oriented 2-manifold (face " + std::to_string(f) + ")");
  return sm;
}

Mesh from_cgal(SurfaceMesh& sm) {
  sm.collect_garbage();
  Mesh out;
  out.V.resize(static_cast<int>(sm.number_of_vertices()), 3);
  for (const auto v : sm.vertices()) {
    const auto& p = sm.point(v);
    out.V.row(static_cast<int>(v.idx())) << p.x(), p.y(), p.z();
  }
  out.F.resize(static_cast<int>(sm.number_of_faces()), 3);
  int f = 0;
  for (const auto face : sm.faces()) {
    int k = 0;
    for (const auto v : CGAL::vertices_around_face(sm.halfedge(face), sm)) out.F(f, k++) = static_cast<int>(v.idx());
    ++f;
  }
  return out;
}

}  // namespace

Result<Mesh> decimate_to(const Mesh& in, int faces) {
  auto sm = to_cgal(in);
  if (!sm) return sm.error();
  if (static_cast<int>(sm->number_of_faces()) > faces) {
    namespace SMS = CGAL::Surface_mesh_simplification;
    // A closed mesh has E = 3F/2 edges: stopping at that edge count leaves about `faces` faces.
    SMS::Count_stop_predicate<SurfaceMesh> stop(static_cast<std::size_t>(faces) * 3 / 2);
    SMS::edge_collapse(*sm, stop,
                       CGAL::parameters::get_cost(SMS::Edge_length_cost<SurfaceMesh>())
                           .get_placement(SMS::Midpoint_placement<SurfaceMesh>()));
  }
  return from_cgal(*sm);
}

Result<Mesh> loop_subdivide(const Mesh& in, int levels) {
  auto sm = to_cgal(in);
  if (!sm) return sm.error();
  if (levels > 0) CGAL::Subdivision_method_3::Loop_subdivision(*sm, CGAL::parameters::number_of_iterations(levels));
  return from_cgal(*sm);
}

}  // namespace chimera::bench
