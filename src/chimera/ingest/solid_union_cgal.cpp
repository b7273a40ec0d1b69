// SPDX-License-Identifier: GPL-3.0-or-later
// Boolean union by CGAL corefinement; CGAL stays inside this translation unit.
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>

#include <string>
#include <vector>

#include "chimera/ingest/make_watertight.hpp"

namespace chimera {

namespace {
// Exact constructions: each union's intersection points feed the next union, and rounding them
// to doubles in between could make the next operand self-intersect.
using K = CGAL::Exact_predicates_exact_constructions_kernel;
using SurfaceMesh = CGAL::Surface_mesh<K::Point_3>;
namespace PMP = CGAL::Polygon_mesh_processing;

SurfaceMesh to_surface_mesh(const Solid& s) {
  SurfaceMesh sm;
  std::vector<SurfaceMesh::Vertex_index> vs(s.V.rows());
  for (int i = 0; i < s.V.rows(); ++i) vs[i] = sm.add_vertex(K::Point_3(s.V(i, 0), s.V(i, 1), s.V(i, 2)));
  for (int f = 0; f < s.F.rows(); ++f)
    if (sm.add_face(vs[s.F(f, 0)], vs[s.F(f, 1)], vs[s.F(f, 2)]) == SurfaceMesh::null_face())
      throw std::runtime_error("operand is not a manifold surface");
  return sm;
}

void from_surface_mesh(SurfaceMesh& sm, MatrixX3d& V, MatrixX3i& F) {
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
      if (k == 3) throw std::runtime_error("non-triangular face in the result");
      F(f, k++) = static_cast<int>(v.idx());
    }
    ++f;
  }
}
}  // namespace

bool union_of_solids(const std::vector<Solid>& solids, MatrixX3d& V_out, MatrixX3i& F_out, std::string* why) {
  V_out.resize(0, 3);
  F_out.resize(0, 3);
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (solids.empty()) return fail("no operand");
  try {
    std::vector<SurfaceMesh> meshes;
    meshes.reserve(solids.size());
    for (size_t i = 0; i < solids.size(); ++i) {
      meshes.push_back(to_surface_mesh(solids[i]));
      if (!CGAL::is_closed(meshes.back())) return fail("part " + std::to_string(i) + " is not closed");
      if (PMP::does_self_intersect(meshes.back()))
        return fail("part " + std::to_string(i) + " intersects itself");
      if (!PMP::does_bound_a_volume(meshes.back())) return fail("part " + std::to_string(i) + " bounds no volume");
    }
    SurfaceMesh acc = std::move(meshes[0]);
    for (size_t i = 1; i < meshes.size(); ++i)
      if (!PMP::corefine_and_compute_union(acc, meshes[i], acc))
        return fail("the union with part " + std::to_string(i) + " is not a valid solid");
    from_surface_mesh(acc, V_out, F_out);
    return true;
  } catch (const std::exception& e) {
    V_out.resize(0, 3);
    F_out.resize(0, 3);
    return fail(std::string("CGAL corefinement failed: ") + e.what());
  }
}

bool self_union(const MatrixX3d& V, const MatrixX3i& F, MatrixX3d& V_out, MatrixX3i& F_out, std::string* why) {
  V_out.resize(0, 3);
  F_out.resize(0, 3);
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  try {
    SurfaceMesh sm = to_surface_mesh(Solid{V, F});
    if (!CGAL::is_closed(sm)) return fail("the surface is not closed");
    // Splits faces along every intersection, then drops the patches that lie inside the volume
    // and stitches the rest: the union of all parts, self-intersecting ones included.
    if (!PMP::experimental::autorefine_and_remove_self_intersections(sm))
      return fail("autorefinement left self-intersections");
    from_surface_mesh(sm, V_out, F_out);
    return true;
  } catch (const std::exception& e) {
    V_out.resize(0, 3);
    F_out.resize(0, 3);
    return fail(std::string("CGAL autorefinement failed: ") + e.what());
  }
}

}  // namespace chimera
