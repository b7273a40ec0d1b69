// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The increase tool (paper section 6, Figure 10(b)): duplicate or triplicate a part.
#include <string>

#include "chimera/evolve/tool_checks.hpp"

namespace chimera {

struct IncreaseOptions {
  // A copy attaches at a spine joint (labelled hips or torso) at least this many of the part's
  // loop radii from the original's attach joint and from every other copy's, so copies do not
  // intersect. Ours: two radii leave one loop diameter of skin between the seams.
  double min_spacing_radii = 2.0;
  // Candidate joints tried per copy, nearest first: the nearest free joint keeps the copy on the
  // attach region; a few more get past a site where the merge fails.
  int max_tries = 3;
};

// m with `copies` more copies (1: duplicate, 2: triplicate) of its part(s) `label`. A family
// ("arm", "leg") is copied as its pair, mirrored, so the shape stays symmetric; a single part
// (head, tail) is copied onto spine joints, which lie on the symmetry plane. Copies keep the
// original's size (the attach region is the same body). Errors (BadInput): no such part, no
// spine joint far enough, every merge error of the last try, an invalid or self-intersecting result.
Result<ToolResult> increase_part(const RiggedModel& m, const std::string& label, int copies,
                                 const ToolOptions& opts = {}, const IncreaseOptions& inc = {});

}  // namespace chimera
