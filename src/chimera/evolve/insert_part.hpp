// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The insert tool (paper section 6, Figure 10(d)): add a part type the shape lacks.
#include <string>

#include "chimera/evolve/tool_checks.hpp"

namespace chimera {

// Where a part of this family plausibly attaches on m: wings and arms at the chest (the last
// joint labelled torso, the top of the spine), a tail at the back of the hips (the hips joint
// furthest back, smallest z), legs at the hips, a head or neck at the chest. -1 when m has no
// such joint.
int insert_joint(const RiggedModel& m, const std::string& family);

// Main with the donor's part(s) `label` (a family moves both sides) inserted at insert_joint,
// scaled by the ratio of body girths (main over donor, clamped): the part keeps its size relative
// to the body it came from. Errors (BadInput): main already has the part, the donor lacks it or
// it is a sliver, no joint to attach at, every merge error, an invalid or self-intersecting result.
Result<ToolResult> insert_part(const RiggedModel& main, const RiggedModel& donor, const std::string& label,
                               const ToolOptions& opts = {});

}  // namespace chimera
