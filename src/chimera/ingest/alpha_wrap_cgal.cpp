// SPDX-License-Identifier: GPL-3.0-or-later
// Solid remeshing by CGAL 3D alpha wrapping, and isotropic remeshing of its result; CGAL stays
// inside this translation unit.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/alpha_wrap_3.h>

#include <array>
#include <stdexcept>
#include <vector>

#include "chimera/core/cgal/surface_mesh.hpp"
#include "chimera/ingest/make_watertight.hpp"

namespace chimera {

namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using SurfaceMesh = CGAL::Surface_mesh<K::Point_3>;
namespace PMP = CGAL::Polygon_mesh_processing;

SurfaceMesh to_surface_mesh(const MatrixX3d& V, const MatrixX3i& F) {
  auto sm = cgal::to_surface_mesh<K::Point_3>(V, F);
  if (!sm) throw std::runtime_error("remeshing needs a manifold surface");
  return std::move(*sm);
}

void from_surface_mesh(SurfaceMesh& sm, MatrixX3d& V, MatrixX3i& F) {
  if (!cgal::from_surface_mesh(sm, V, F)) throw std::runtime_error("non-triangular face in the result");
}
}  // namespace

void alpha_wrap(const MatrixX3d& V, const MatrixX3i& F, double alpha, double offset, MatrixX3d& V_out,
                MatrixX3i& F_out) {
  std::vector<K::Point_3> points;
  std::vector<std::array<std::size_t, 3>> faces;
  cgal::to_polygon_soup(V, F, points, faces);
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
