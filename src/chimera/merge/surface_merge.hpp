// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Surface merging (paper section 4.1): joins a part to the main shape across a gap with the
// optimal boundary bridge triangulation, then refines and smooths the seam.
#include <Eigen/Core>
#include <array>
#include <vector>

#include "chimera/core/mesh.hpp"
#include "chimera/core/status.hpp"
#include "chimera/merge/bridge_triangulation.hpp"
#include "chimera/merge/seam_smoothing.hpp"
#include "chimera/merge/warp_loop.hpp"

namespace chimera {

struct SeamQuality {
  int faces = 0;
  double min_angle_deg = 0.0;    // smallest interior angle over the seam faces
  double mean_regularity = 0.0;  // mean E_r (paper Eq. 3) over the seam faces; 0 is equilateral
};
SeamQuality seam_quality(const MatrixX3d& V, const MatrixX3i& F, const std::vector<int>& faces);

struct SurfaceMergeOptions {
  // Gap opened between the loops before bridging, in mean loop edge lengths, by shifting the part
  // along its loop plane's normal (only as far as needed, see gap_shift). 0 bridges as placed.
  double gap = 0.5;
  // Loops whose centroids are farther apart than this times the larger loop diameter are refused.
  double max_distance = 2.0;
  BridgeOptions bridge;
  bool refine = true;
  bool smooth = true;
  SeamSmoothingOptions smoothing;
  // Test the seam (and the part against the main body) for self-intersections. When smoothing or
  // refinement makes the seam intersect, the merge falls back to less of them before failing.
  bool check_intersections = true;
  // Move the part's loop onto main's (a gap in front of it) when the band between them is wide,
  // fading over the part (warp_loop.hpp), when the unwarped seam failed or has slivers (an angle
  // below warp_options.below_min_angle). Ours. The better of the two seams is kept (fewer
  // slivers, then lower mean E_r).
  bool warp = true;
  LoopWarpOptions warp_options;
};

struct SurfaceMerge {
  Mesh mesh;  // main's vertices and faces first, then the part's, then the seam's
  std::vector<int> main_to_merged;  // #V_main: main vertex -> merged vertex
  std::vector<int> part_to_merged;  // #V_part: part vertex -> merged vertex
  std::vector<int> new_vertices;    // merged vertices created by seam refinement (the last ones)
  // Per new vertex, the nearest merged loop vertex on each side and the blend t: interpolate its
  // attributes (skin weights) as (1 - t) anchor[0] + t anchor[1].
  std::vector<std::array<int, 2>> new_vertex_anchors;
  std::vector<double> new_vertex_blend;
  std::vector<int> seam_faces;      // merged faces of the bridge, after refinement
  std::vector<int> moved_vertices;  // merged vertices that smoothing moved
  std::vector<int> main_loop, part_loop;  // the loops as used (oriented with their mesh on the left)
  Eigen::Vector3d part_shift = Eigen::Vector3d::Zero();  // translation applied to the part first
  double bridge_cost = 0.0;  // sum of E_m over the bridge triangles
  int bridge_triangles = 0;  // before refinement (m + n)
  bool refined = false;
  bool smoothed = false;
  bool warped = false;    // the part's loop was warped onto main's (moved_vertices include it)
  double max_band = 0.0;  // widest loop-to-loop distance, in mean edges, when the warp was tried
  int seam_intersections = 0;  // seam face pairs found intersecting (only naive_zip returns > 0)
  SeamQuality quality;
};

// Merges part into main. Each loop lists the vertex indices of a boundary loop of its mesh, in
// either direction. Errors (BadInput): an invalid mesh, a loop with fewer than 3 vertices or that
// is not a boundary loop, loops too far apart, a part that intersects the main body, or a seam
// that self-intersects even without refinement and smoothing.
Result<SurfaceMerge> surface_merge(const Mesh& main, const std::vector<int>& main_loop, const Mesh& part,
                                   const std::vector<int>& part_loop, const SurfaceMergeOptions& opts = {});

// Baseline for comparison: the same gap and checks, but the loops are zipped greedily by nearest
// vertices (naive_zip_bridge) and neither refined nor smoothed. A self-intersecting zip is not an
// error here; it is counted in seam_intersections.
Result<SurfaceMerge> naive_zip(const Mesh& main, const std::vector<int>& main_loop, const Mesh& part,
                               const std::vector<int>& part_loop, const SurfaceMergeOptions& opts = {});

}  // namespace chimera
