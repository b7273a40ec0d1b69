// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The combine tool (paper section 6, Figure 10(c)): the upper body of a humanoid on the lower
// body of a quadruped or bird-like shape, a centaur-like creature.
#include "chimera/evolve/tool_checks.hpp"

namespace chimera {

// The humanoid's torso with everything above it (part_subtree: arms, neck, head) in place of
// the lower body's neck (and head), or of its head when it has no neck. The torso is scaled by
// the ratio of the loop radii (its waist onto the neck's base). Errors (BadInput): classes other
// than quadruped/bird for `lower` or humanoid for `upper`, a missing torso or neck/head, every
// merge error, an invalid or self-intersecting result.
Result<ToolResult> combine_bodies(const RiggedModel& lower, const RiggedModel& upper, const ToolOptions& opts = {});

}  // namespace chimera
