// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Automatic rigging by template embedding, after Baran and Popovic, "Automatic Rigging and
// Animation of 3D Characters" (SIGGRAPH 2007, "Pinocchio").
//
// Pinocchio packs spheres into the mesh to approximate its medial surface and connects their
// centres into a graph. Here the candidate graph is the mean-curvature-flow curve skeleton instead
// (curve_skeleton): it is computed in about half a second, it is a 1-D graph whose branches are the
// limbs already (so the discrete search is small), its nodes lie close to the medial axis, and
// CGAL gives it with a proven implementation. The rest follows the paper: the template's reduced
// skeleton (root, branch joints and ends) is mapped onto graph nodes minimizing a sum of bone
// penalties (length ratios, direction, symmetry, feet at the bottom, ends at graph ends, shared
// paths); the degree-2 joints are then placed along the embedded paths by a continuous refinement
// of their arc-length positions against the template's bone lengths and directions.
//
// Input frame: the mesh is normalized (+Y up, +Z forward, resting on y = 0, x = 0 its symmetry
// plane, +X the character's left). The method is scale invariant.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "chimera/core/mesh.hpp"
#include "chimera/core/skeleton.hpp"
#include "chimera/core/status.hpp"
#include "chimera/rig/curve_skeleton.hpp"
#include "chimera/rig/medial_graph.hpp"
#include "chimera/rig/skeleton_templates.hpp"

namespace chimera {

struct EmbedOptions {
  MedialGraphOptions graph;
  CurveSkeletonOptions skeleton;
  // Discrete penalty weights (the paper learns its weights by a max-margin fit on examples; these
  // were tuned by hand on the bundled characters, with lengths in units of the mesh height).
  double w_length = 1.0;      // (log of embedded / template bone length)^2
  double w_direction = 4.0;   // (angle beyond the bone's tolerance, radians)^2
  double w_symmetry = 2.0;    // left/right bone length mismatch and mirror-position error
  double w_foot = 8.0;        // foot height above the lowest node
  double w_end = 4.0;         // template end joint away from a graph end
  double w_junction = 1.0;    // template branch joint away from a graph junction
  double w_shared = 6.0;      // length of graph path used by two bones
  double w_same_node = 10.0;  // two reduced joints on one graph node
  double w_prior = 0.5;       // distance from the template position scaled to the bounding box
  double w_detour = 1.0;      // path longer than the straight bone
  double w_side = 40.0;       // sided joint on the wrong side of x = 0
  double w_midline = 8.0;     // midline joint off x = 0
  double w_head_junction = 1.5;  // bonus for the head at the first side branch of its path
  double optional_cost = 3.0; // an optional chain (a tail) costing more than this is dropped
  int candidates = 160;       // graph nodes kept per reduced joint for the search
  int sweeps = 4;             // coordinate-descent sweeps of the discrete refinement
  int samples = 64;           // arc-length samples per chain in the continuous refinement
  // Compute the per-joint report and move joints found outside the mesh inside (the part that
  // costs O(#F) per joint); guess_class turns it off to compare templates by cost alone.
  bool report = true;
  // Skeletons tried (with different collapse lengths) while the penalty per bone stays above
  // retry_cost_per_bone; only the overload that computes the skeleton retries.
  int attempts = 3;
  double retry_cost_per_bone = 1.5;
};

struct JointReport {
  std::string name;
  std::string label;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // mesh frame
  double winding_number = 0.0;      // of the mesh around the joint
  bool inside = false;              // winding number above 1/2
  double distance_to_medial = 0.0;  // to the nearest curve-skeleton edge (the candidate curve)
  double distance_to_surface = 0.0;
  bool reduced = false;             // a branch or end joint placed by the discrete search
  bool moved_inside = false;        // its candidate was outside; moved to the local chord middle
};

struct EmbedResult {
  Skeleton skeleton;       // joints in the mesh frame, rest transforms, inverse binds at rest
  std::vector<JointReport> joints;  // one per skeleton joint, same order
  std::vector<std::string> dropped;  // optional template joints not embedded (no tail found)
  double cost = 0.0;       // discrete penalty of the chosen embedding
  double cost_per_bone = 0.0;
  int num_inside() const;
};

// Embeds the template into the mesh using its precomputed curve skeleton. Fails with BadInput when
// the graph cannot hold the template (fewer ends than the template needs, or no embedding at all).
Result<EmbedResult> embed_skeleton(const MatrixX3d& V, const MatrixX3i& F, const CurveSkeleton& cs,
                                   const SkeletonTemplate& t, const EmbedOptions& opts = {});
// Computes the curve skeleton first (again, with other contraction settings, for a poor fit).
Result<EmbedResult> embed_skeleton(const MatrixX3d& V, const MatrixX3i& F, const SkeletonTemplate& t,
                                   const EmbedOptions& opts = {});

}  // namespace chimera
