// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// What every structure alteration tool (paper section 6) shares: its result, its options, the
// validity test of a result, and the sizes a tool scales an incoming part by.
#include <string>
#include <vector>

#include "chimera/core/model.hpp"
#include "chimera/core/status.hpp"
#include "chimera/merge/merge_part.hpp"

namespace chimera {

struct ToolResult {
  RiggedModel model;
  std::string tool;                // "replace", "increase", "combine" or "insert"
  std::vector<std::string> parts;  // labels (or families) moved or added
  std::string detail;              // one line: "head onto head", "wing at chest", ...
};

struct ToolOptions {
  ToolOptions();
  // Base merge options. compare_naive is off: the naive zip is a report for `chimera merge`, not
  // needed to build a suggestion, and it costs a second seam per merge.
  PartMergeOptions merge;
  // A donor part is only transplanted when its loop has at least this many vertices and its area
  // is at least this fraction of its model's. Ours: some rigs label vestigial bones (Frankie's
  // "wings" are 5-vertex stubs of 7e-5 area) and a merge of such a sliver gives a degenerate seam.
  int min_loop_vertices = 8;
  double min_area_fraction = 0.01;
  // Insert: the incoming part is scaled by the ratio of the attach regions' girths (main's over
  // the donor's, see body_girth), clamped to this range so one odd loop cannot blow a part up.
  double min_scale = 0.25, max_scale = 4.0;
  // Test every result again for self-intersections (check_tool_result) after the merges. Off:
  // merge_part already refuses a part that meets the body (every other part included) and a seam
  // or smoothing that folds, so the second test (about 50 ms on 40k faces, a third of a tool's
  // time) never refused anything; the tool tests check the property on the whole result.
  bool recheck_intersections = false;
};

// "arm" for "arm.L" / "arm.R"; the label itself otherwise.
std::string label_family(const std::string& label);

// The radius of the torso where limbs attach: the largest loop radius (loop_frame) among the
// torso's boundary loops, or the hips' when there is no torso, or 5% of the bounding diagonal.
double body_girth(const RiggedModel& m);

// Empty when part p of m is fit to transplant (see ToolOptions); else why not.
std::string transplant_problem(const RiggedModel& m, int p, const ToolOptions& opts);

// Moves m so that it rests on y = 0 (the canonical frame), as a merge can lower or raise it.
void rest_on_ground(RiggedModel& m);

// Faces of `after` with a vertex whose position (bit for bit) is not a vertex of `before`: what a
// merge added or moved. A merge keeps main's untouched vertices exactly where they were.
std::vector<int> changed_faces(const Mesh& before, const Mesh& after);

// OK when m is one closed, oriented 2-manifold without self-intersections (no part intersects
// another), rigged, with weights >= 0 summing to 1 on every vertex; else BadInput with the reason.
// With `before` (the shape the tool started from, itself free of self-intersections, in the same
// place), only pairs with a changed face are tested: the same answer at a fraction of the cost.
// intersections = false skips that test (see ToolOptions::recheck_intersections).
Status check_tool_result(const RiggedModel& m, const Mesh* before = nullptr, bool intersections = true);

}  // namespace chimera
