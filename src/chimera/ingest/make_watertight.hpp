// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Ingest step 1: turn a character's surface into one closed, oriented, single-component 2-manifold
// without self-intersections, the kind of solid that segmentation, merging and printing assume.
//
// The repair is as light as the input allows. A watertight input passes through untouched. A
// closed single piece that intersects itself is mended locally when the intersections are few
// (each cluster of them cut out with a few rings around and refilled), and otherwise kept as
// modelled, with the count reported (wrapping it would cost its detail). An open
// or multi-part input loses its specks, has its holes filled (refined and faired) and its parts
// oriented outwards and united into one solid: by a corefinement boolean, or by autorefinement
// when parts intersect themselves; parts modelled with a narrow gap between them are joined by thin
// prisms. Where all that fails (a part stays far apart, CGAL gives up or loses the shape) the
// whole surface is remeshed as a solid by alpha wrapping. Skin weights, UVs, normals, colours and
// materials are carried onto the result from the input by closest-point interpolation.
#include <string>
#include <utility>
#include <vector>

#include "chimera/core/mesh.hpp"
#include "chimera/core/model.hpp"
#include "chimera/core/status.hpp"
#include "chimera/ingest/blend_junction_weights.hpp"

namespace chimera {

// Local repair of a closed surface's self-intersections (refill_self_intersections). The paper
// assumes watertight inputs and gives no constants for this step; these are ours.
struct RefillOptions {
  // The region cut out around a cluster of intersecting faces starts one ring of faces beyond
  // them and grows a ring at a time, up to this many, until its refill touches nothing. Ten
  // rings of a 20k-35k face character are about 2% of its height: enough for a hand sunk in a
  // thigh, small enough that a failure is cheap (the caller then wraps).
  int max_rings = 10;
  // After all clusters are refilled the surface is tested again; pairs left (between two
  // refills) are clustered and refilled anew, at most this many times in all.
  int max_rounds = 3;
  // Patches are refined to the density around them and faired (C1 membrane).
  bool fair = true;
  // Surface pieces that a region encloses, such as the part of a finger inside a thigh and the
  // patch of thigh under it, are cut out with it when each is below this fraction of the faces;
  // a larger one means that the region straddles a limb, so it grows instead.
  double max_enclosed_fraction = 0.02;
};

// One cluster of intersecting faces: connected by intersections and shared vertices.
struct RefilledCluster {
  int pairs = 0;   // intersecting face pairs, when first found
  int faces = 0;   // faces involved
  int sides = 0;   // vertex-connected pieces of surface among them (2 or more: parts touching)
  double centre[3] = {0, 0, 0};
  double extent = 0;   // bounding-box diagonal of the faces involved
  int round = 0;       // in which round it was found
  int rings = 0;       // rings of the region that was refilled; 0: not mended
  int faces_removed = 0, faces_added = 0;
  int faces_enclosed = 0;  // of the removed: pieces the region enclosed (parts sunk in others)
};

struct RefillReport {
  std::vector<RefilledCluster> clusters;
  int faces_removed = 0, faces_added = 0;
  int vertices_kept = 0;  // input vertices that are still in the surface, at their positions
  int pairs_left = 0;     // after the last round (0 on success)
};

// The paper assumes watertight inputs and gives no constants for this step; these are ours.
struct WatertightOptions {
  // Components (vertex-connected) whose area is below this fraction of the total are dropped.
  double min_component_area_fraction = 0.005;
  // Holes are triangulated, refined to the surrounding density and faired (C1 membrane).
  bool fair_holes = true;
  // A closed single piece that intersects itself is mended locally when it has at most this many
  // intersecting face pairs. Otherwise, or if that fails, it is kept as modelled (and the
  // report's self_intersections_after says so) unless keep_closed_self_intersecting is false:
  // then it is repaired like an open mesh, which usually means wrapping.
  int max_local_repair_pairs = 200;
  bool keep_closed_self_intersecting = true;
  // How the local repair cuts out and refills the regions around the intersections.
  RefillOptions refill;
  // Where the repair joins pieces skinned to different bones, the weights are blended across.
  JunctionBlendOptions junction_blend;
  // Skip the fill-and-union attempt and wrap directly.
  bool force_wrap = false;
  // Parts the union leaves apart are joined by thin prisms across gaps up to this fraction of
  // the diagonal (wider gaps: the shape is wrapped); prism radius at least bridge_radius_fraction.
  double max_bridge_gap_fraction = 0.01;
  double bridge_radius_fraction = 0.003;
  // Alpha wrapping: carving-ball size and offset as fractions 1/ratio of the bounding-box diagonal.
  // diag/60 takes about 1 s of CPU on snoutx10k (diag/100: 2.3 s); gaps narrower than alpha,
  // such as between fingers, get filled, and the surface moves out by the offset.
  double wrap_alpha_ratio = 60.0;
  double wrap_offset_ratio = 1500.0;
  // When the wrap leaves several shells, it is retried with alpha multiplied by this, at most
  // wrap_retries times, so that narrow gaps between parts get bridged.
  double wrap_alpha_growth = 1.6;
  int wrap_retries = 3;
  // When the one-shell wrap has handles, it is retried with alpha divided by wrap_alpha_growth, at
  // most this many times, and kept while it has fewer handles and stays one shell.
  int wrap_genus_retries = 2;
  // Isotropic remeshing of the wrap to about this many faces (0: the input's face count, at least
  // 5000); negative disables remeshing.
  int remesh_target_faces = 0;
  int remesh_iterations = 3;
};

struct WatertightReport {
  bool already_watertight = false;  // the input passed through unchanged (or only flipped)
  std::vector<std::string> steps;   // what was done, in order, one short sentence each
  // The input after welding.
  int vertices_before = 0, faces_before = 0;
  int components_before = 0, boundary_edges_before = 0, nonmanifold_edges_before = 0;
  int nonmanifold_vertices_before = 0, inconsistent_edges_before = 0;
  int self_intersections_before = 0;  // intersecting face pairs
  double volume_before = 0.0;         // signed; meaningful only for closed inputs
  // What was done.
  int self_intersections_removed = 0;  // face pairs mended locally on a closed input
  int components_removed = 0;
  double area_removed_fraction = 0.0;
  int holes_filled = 0;
  int holes_unfilled = 0;
  bool orientation_fixed = false;
  bool union_used = false;
  int union_operands = 0;
  int bridges = 0;  // prisms added to join parts that stayed apart
  bool wrap_used = false;
  double wrap_alpha = 0.0, wrap_offset = 0.0;  // model units
  bool remeshed = false;
  std::string fallback_reason;  // why the light repair was abandoned for the wrap; empty otherwise
  bool uv_transferred = false;  // UVs were re-derived by closest point (false: kept, or none)
  // The result.
  int self_intersections_after = 0;  // non-zero only for a closed input kept as modelled
  int vertices_after = 0, faces_after = 0;
  int genus_after = -1;
  double volume_after = 0.0;
  double max_weight_transfer_distance = 0.0;  // largest vertex-to-source distance, model units
  // Skin weights blended where the repair joined surfaces skinned apart (blend_junction_weights).
  int weight_junction_edges = 0, weight_blended_vertices = 0;
  double seconds = 0.0;

  // One line, e.g. "filled 7 holes, united 9 parts: 3520 -> 3911 faces, 1 component, 0.21 s".
  std::string summary() const;
};

// Repairs m in place (mesh, weights and per-vertex/per-corner attributes; skeleton, clips and
// materials untouched). Errors: an empty or invalid mesh, a surface without area or volume, or a
// repair that could not produce a valid solid (m is then left unchanged).
Result<WatertightReport> make_watertight(RiggedModel& m, const WatertightOptions& opts = {});

// True when (V, F) is one closed, manifold, consistently oriented component without
// self-intersections and with positive volume; otherwise `why` names the first defect.
bool is_watertight_solid(const MatrixX3d& V, const MatrixX3i& F, std::string* why = nullptr);

// ---- The steps, usable alone. CGAL does the geometry, each in its own *_cgal.cpp file. ----

struct HoleFilling {
  int holes_filled = 0;
  int holes_unfilled = 0;   // boundary cycles CGAL could not close
  int split_vertices = 0;   // vertices duplicated to make the soup a manifold surface
};
// Makes the soup (V #V by 3, F #F by 3) an oriented surface (duplicating vertices at non-manifold
// spots), then closes every boundary cycle with a patch, refined and faired when `fair`.
// V_out holds only referenced vertices: the input's (duplicated where split) and the patches'.
// (close_holes_cgal.cpp)
HoleFilling fill_holes(const MatrixX3d& V, const MatrixX3i& F, bool fair, MatrixX3d& V_out, MatrixX3i& F_out);

// Fills those holes of the surface (V #V by 3, F #F by 3) whose border vertices are all flagged in
// hole_vertex (#V), with patches refined to the density around them and, when `fair`, faired.
// The patches' faces (F_patch) index V for its vertices and #V + i for row i of V_new. Returns the
// number of holes filled, or -1 when (V, F) is no manifold surface or a hole could not be filled.
// (close_holes_cgal.cpp)
int fill_flagged_holes(const MatrixX3d& V, const MatrixX3i& F, const std::vector<char>& hole_vertex, bool fair,
                       MatrixX3d& V_new, MatrixX3i& F_patch);

// Removes the self-intersections of a closed, oriented, manifold surface (V #V by 3, F #F by 3)
// region by region: the intersecting faces are clustered, and each cluster's faces plus k rings
// around them are cut out and the holes refilled (fill_flagged_holes), k growing until the
// patches intersect nothing. Regions are grown into unions of discs first (enclosed small
// pieces are cut out with them), so the genus and the single component are kept. Everything
// outside the regions is kept exactly: V_out starts with the surviving input vertices in their
// order, then the patches' vertices. Known intersecting pairs can be passed to save a test.
// Returns false, V and F untouched, when some cluster could not be mended.
bool refill_self_intersections(MatrixX3d& V, MatrixX3i& F, const RefillOptions& opts = {},
                               RefillReport* report = nullptr,
                               const std::vector<std::pair<int, int>>* known_pairs = nullptr);

// Removes the self-intersections of a closed manifold surface locally: the faces around each one
// are removed and the hole refilled, growing the region until the patch fits (CGAL's experimental
// remove_self_intersections; genus kept). Returns false, V and F untouched, when any remain.
// (close_holes_cgal.cpp)
bool remove_self_intersections_locally(MatrixX3d& V, MatrixX3i& F);

// Boolean union of closed, outward-oriented solids that do not intersect themselves (they may
// intersect each other), by corefinement with exact constructions. On failure returns false,
// with the reason in *why, and leaves V_out/F_out empty. (solid_union_cgal.cpp)
struct Solid {
  MatrixX3d V;  // #V by 3
  MatrixX3i F;  // #F by 3
};
bool union_of_solids(const std::vector<Solid>& solids, MatrixX3d& V_out, MatrixX3i& F_out, std::string* why);

// Union of all the parts of one closed surface, each part possibly intersecting itself: CGAL's
// (experimental) autorefinement, which splits faces along every intersection and removes the
// patches inside the volume. Shells nested inside others without touching them remain. On failure
// returns false with the reason in *why. (solid_union_cgal.cpp)
bool self_union(const MatrixX3d& V, const MatrixX3i& F, MatrixX3d& V_out, MatrixX3i& F_out, std::string* why);

// CGAL::alpha_wrap_3 of a triangle soup: a closed, 2-manifold, outward surface without
// self-intersections enclosing the input at distance `offset`, not entering gaps narrower than
// `alpha`. (alpha_wrap_cgal.cpp)
void alpha_wrap(const MatrixX3d& V, const MatrixX3i& F, double alpha, double offset, MatrixX3d& V_out,
                MatrixX3i& F_out);
// Isotropic remeshing of a closed mesh towards edges of length `target_edge`. (alpha_wrap_cgal.cpp)
void remesh_isotropic(MatrixX3d& V, MatrixX3i& F, double target_edge, int iterations);

}  // namespace chimera
