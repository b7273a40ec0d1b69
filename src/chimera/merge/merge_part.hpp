// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Exchanging labelled parts between two repository entries (paper section 4, as `chimera merge`
// and the evolution tools use it): cut the part (and the parts below it) out of the donor, place it
// onto main's loop where main's own part of that label was (replace) or at a site cut open next to
// a joint (insert), and merge. A family label ("arm") moves the symmetric pair arm.L, arm.R, one
// merge after the other, the user transform mirrored (x -> -x) for the right side.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "chimera/core/model.hpp"
#include "chimera/core/status.hpp"
#include "chimera/merge/merge_models.hpp"
#include "chimera/merge/place_part.hpp"

namespace chimera {

// Indices of the parts labelled `name`, or when none is, of the parts of the family `name`
// (labels "name.<side>", e.g. arm.L and arm.R for "arm"), in part order.
std::vector<int> find_parts(const Metadata& meta, const std::string& name);

// "a, b, c": the distinct part labels, for error messages.
std::string part_labels(const Metadata& meta);

// Part `p` of m with every part below it (parts whose first joint descends from p's joints), as
// one Part: the union of faces and joints, labelled like p, with the loops it shares with the
// rest of the model (those of its parts that no other part of the subtree holds).
Part part_subtree(const RiggedModel& m, int p);

struct PartMergeOptions {
  // Replace main's part(s) of this label or family; empty: the part's own label, when main has it.
  std::string onto;
  // Insert at this joint of main (a name) instead of replacing.
  std::string at_joint;
  // Applied after the automatic placement: scale and Euler angles (degrees, R = Rz Ry Rx) about
  // the placed loop's centroid, then a translation in main's units.
  double user_scale = 1.0;
  Eigen::Vector3d user_euler_deg = Eigen::Vector3d::Zero();
  Eigen::Vector3d user_translation = Eigen::Vector3d::Zero();
  // Insert: scale the part by the ratio of the bodies' bounding-box diagonals (main over donor),
  // so that wings of a small donor stay in proportion on a large main; false keeps its size.
  bool scale_to_body = true;
  // Insert: the part's loop sits this many (placed) loop radii off the surface before the gap is
  // opened, so it clears the curvature of main around the hole. Ours.
  double lift = 0.1;
  PlaceOptions place;
  HoleOptions hole;
  MergeOptions merge;
  // Also zip the same loops naively (nearest vertices, no refinement) and report its seam quality.
  bool compare_naive = true;
  // Names for errors: BadInput errors carry main_file (main lacks a part or joint) or part_file
  // (the donor lacks the part; the placement fails).
  std::string main_file, part_file;
};

struct PartMergeStep {
  std::string part_label;  // donor part merged
  std::string onto_label;  // main part it replaced; empty for an insert
  std::string at_joint;    // main joint it was inserted at; empty for a replace
  Similarity placement;    // applied to the donor part (automatic placement, then the user's)
  int main_loop_vertices = 0, part_loop_vertices = 0;
  int part_vertices = 0, part_faces = 0, part_joints = 0;
  int removed_main_faces = 0;  // main faces replaced or cut open
  std::string attach_joint;    // main joint the part's root now hangs from
  bool split_bone = false;     // a new joint was inserted on a bone
  MergeReport report;
  SeamQuality seam;
  bool refined = false, smoothed = false;
  bool warped = false;    // the part's loop was warped onto main's (SurfaceMerge::warped)
  double max_band = 0.0;  // loop-to-loop band width in mean edges, when the warp was tried
  bool naive_compared = false;
  SeamQuality naive_seam;
  int naive_intersections = 0;
  // Milliseconds: cutting the part (and main's part) out, placing, opening the hole, naive zip.
  double remove_ms = 0, place_ms = 0, hole_ms = 0, naive_ms = 0;
};

struct PartMergeResult {
  // One closed 2-manifold when main and donor were; main's clips; the parts of both, the seam
  // faces given to the merged part, whose loop is now main's side of the seam.
  RiggedModel model;
  std::vector<PartMergeStep> steps;
};

// Merges the donor's part(s) `part` into main as described above. Errors (BadInput): a part label
// the donor lacks (the available ones listed), an --onto label main lacks, an unknown joint, a
// part with no boundary, and every error of open_hole and merge_models (loops too far apart, a
// placement that intersects the main body).
Result<PartMergeResult> merge_part(const RiggedModel& main, const RiggedModel& donor, const std::string& part,
                                   const PartMergeOptions& opts = {});

}  // namespace chimera
