// SPDX-License-Identifier: GPL-3.0-or-later
// The only CGAL translation unit of the rig stage: it takes ~30 s to compile, so nothing else
// lives here.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Mean_curvature_flow_skeletonization.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Count_stop_predicate.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Edge_length_cost.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Midpoint_placement.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>
#include <stdexcept>
#include <string>

#include "chimera/core/geometry.hpp"
#include "chimera/core/topology.hpp"
#include "chimera/rig/curve_skeleton.hpp"

namespace chimera::cs_detail {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using SurfaceMesh = CGAL::Surface_mesh<Kernel::Point_3>;
using Skeletonization = CGAL::Mean_curvature_flow_skeletonization<SurfaceMesh>;
using MesoEdge = boost::graph_traits<Skeletonization::Meso_skeleton>::edge_descriptor;

}  // namespace chimera::cs_detail

// The run-to-run variation of the skeleton. The flow's edge collapse (CGAL 5.5,
// Mean_curvature_flow_skeletonization::collapse_short_edges) visits the short edges of its
// Polyhedron_3 meso-skeleton in the order of a std::set<edge_descriptor>, and HDS_edge's operator<
// compares halfedge addresses: the collapse order, hence the skeleton, followed the heap layout
// (another test run before, gtest_repeat, a different allocation history). Order the set by the
// halfedge ids instead. They are unique and stable during every collapse pass: the flow numbers
// all halfedges at construction and again (compute_incident_angle) at the start of each split
// pass, the last of which splits nothing, and a collapse only removes halfedges. Only this
// translation unit instantiates the meso-skeleton type, so the specialization is seen by every use.
template <>
struct std::less<chimera::cs_detail::MesoEdge> {
  static std::size_t key(const chimera::cs_detail::MesoEdge& e) {
    const auto h = e.halfedge();
    return std::min<std::size_t>(h->id(), h->opposite()->id());
  }
  bool operator()(const chimera::cs_detail::MesoEdge& a, const chimera::cs_detail::MesoEdge& b) const {
    return key(a) < key(b);
  }
};

namespace chimera {

namespace {

using cs_detail::Kernel;
using cs_detail::Skeletonization;
using cs_detail::SurfaceMesh;

// The flow's preconditions (one closed component); CGAL asserts or loops on anything else.
std::string check_input(const MatrixX3d& V, const MatrixX3i& F) {
  if (F.rows() < 4 || V.rows() < 4) return "mesh has too few faces for a curve skeleton";
  if (!V.allFinite()) return "mesh has non-finite vertex positions";
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      if (F(f, k) < 0 || F(f, k) >= V.rows()) return "face index out of range";
  const TopologyReport t = analyze_topology(F, static_cast<int>(V.rows()));
  if (!t.closed()) return "mesh is not closed (" + std::to_string(t.boundary_edges) + " boundary, " +
                          std::to_string(t.nonmanifold_edges) + " non-manifold edges)";
  if (!t.manifold()) return "mesh has non-manifold vertices";
  if (!t.oriented()) return "mesh is not consistently oriented";
  if (t.components != 1) return "mesh has " + std::to_string(t.components) + " components, expected 1";
  if (t.isolated_vertices > 0) return "mesh has unreferenced vertices";
  if (!(std::abs(signed_volume(V, F)) > 0.0)) return "mesh encloses no volume";
  return {};
}

// CGAL's skeleton graph numbers nodes and edges in an order that can follow heap addresses, so
// two runs on the same mesh may differ; sort nodes by position and edges by node pair so that
// everything downstream (the discrete embedding breaks ties by index) is reproducible.
CurveSkeleton canonical_order(CurveSkeleton in) {
  const int n = in.num_nodes();
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    for (int k = 0; k < 3; ++k)
      if (in.P(a, k) != in.P(b, k)) return in.P(a, k) < in.P(b, k);
    return in.vertices[a] < in.vertices[b];
  });
  std::vector<int> rank(n);
  for (int i = 0; i < n; ++i) rank[order[i]] = i;
  CurveSkeleton out;
  out.surface = std::move(in.surface);
  out.P.resize(n, 3);
  out.vertices.resize(n);
  for (int i = 0; i < n; ++i) {
    out.P.row(i) = in.P.row(order[i]);
    out.vertices[i] = std::move(in.vertices[order[i]]);
    std::sort(out.vertices[i].begin(), out.vertices[i].end());
  }
  std::vector<std::pair<int, int>> edges;
  for (int e = 0; e < in.E.rows(); ++e) {
    const int a = rank[in.E(e, 0)], b = rank[in.E(e, 1)];
    edges.emplace_back(std::min(a, b), std::max(a, b));
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  out.E.resize(static_cast<int>(edges.size()), 2);
  for (int e = 0; e < static_cast<int>(edges.size()); ++e) out.E.row(e) << edges[e].first, edges[e].second;
  return out;
}

}  // namespace

Result<CurveSkeleton> curve_skeleton(const MatrixX3d& V, const MatrixX3i& F,
                                     const CurveSkeletonOptions& opts) {
  if (const std::string why = check_input(V, F); !why.empty()) return bad_input("", why);
  return guard("", [&]() -> CurveSkeleton {
    SurfaceMesh sm;
    std::vector<SurfaceMesh::Vertex_index> vid(V.rows());
    for (int i = 0; i < V.rows(); ++i) vid[i] = sm.add_vertex(Kernel::Point_3(V(i, 0), V(i, 1), V(i, 2)));
    for (int f = 0; f < F.rows(); ++f)
      if (sm.add_face(vid[F(f, 0)], vid[F(f, 1)], vid[F(f, 2)]) == SurfaceMesh::null_face())
        throw InputError("mesh is not an oriented 2-manifold (face " + std::to_string(f) + ")");

    // The flow's cost grows with the vertex count (its initial Voronoi poles and its final
    // collapse dominate), while the skeleton only needs the limbs resolved: decimate first.
    // Shortest-edge-first collapses at midpoints keep the triangles regular, which the flow likes.
    if (opts.max_faces > 0 && static_cast<int>(sm.number_of_faces()) > opts.max_faces) {
      namespace SMS = CGAL::Surface_mesh_simplification;
      SMS::Count_stop_predicate<SurfaceMesh> stop(static_cast<std::size_t>(opts.max_faces) * 3 / 2);
      SMS::edge_collapse(sm, stop,
                         CGAL::parameters::get_cost(SMS::Edge_length_cost<SurfaceMesh>())
                             .get_placement(SMS::Midpoint_placement<SurfaceMesh>()));
      sm.collect_garbage();
    }
    CurveSkeleton out;
    out.surface.resize(static_cast<int>(sm.number_of_vertices()), 3);
    for (const auto v : sm.vertices()) {
      const auto& p = sm.point(v);
      out.surface.row(static_cast<int>(v.idx())) << p.x(), p.y(), p.z();
    }

    Skeletonization mcs(sm);
    mcs.set_max_triangle_angle(opts.max_triangle_angle * M_PI / 180.0);
    mcs.set_min_edge_length(opts.min_edge_length_factor * bounding_box(V).diagonal());
    mcs.set_quality_speed_tradeoff(opts.quality_speed_tradeoff);
    mcs.set_medially_centered_speed_tradeoff(opts.medially_centered_speed_tradeoff);
    mcs.set_is_medially_centered(opts.medially_centered);
    mcs.set_area_variation_factor(opts.area_variation_factor);
    mcs.set_max_iterations(static_cast<std::size_t>(std::max(1, opts.max_iterations)));
    Skeletonization::Skeleton sk;
    mcs(sk);

    const int n = static_cast<int>(boost::num_vertices(sk));
    if (n == 0) throw std::runtime_error("curve skeleton is empty");
    out.P.resize(n, 3);
    out.vertices.resize(n);
    for (int i = 0; i < n; ++i) {
      const auto& p = sk[i].point;
      out.P.row(i) << p.x(), p.y(), p.z();
      for (const auto v : sk[i].vertices) out.vertices[i].push_back(static_cast<int>(v.idx()));
    }
    out.E.resize(static_cast<int>(boost::num_edges(sk)), 2);
    int e = 0;
    for (const auto ed : CGAL::make_range(boost::edges(sk))) {
      out.E(e, 0) = static_cast<int>(boost::source(ed, sk));
      out.E(e, 1) = static_cast<int>(boost::target(ed, sk));
      ++e;
    }
    if (!out.P.allFinite()) throw std::runtime_error("curve skeleton has non-finite positions");
    return canonical_order(std::move(out));
  });
}

}  // namespace chimera
