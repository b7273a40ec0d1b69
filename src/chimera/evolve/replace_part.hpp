// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The replace tool (paper section 6, Figure 10(a)): exchange parts that carry the same label.
#include <string>

#include "chimera/evolve/tool_checks.hpp"

namespace chimera {

// Main with its part(s) `label` (a label, or a family: "arm" moves arm.L and arm.R, keeping the
// pair a pair) replaced by the donor's. The incoming part is scaled by the ratio of the two loop
// radii (merge_part's placement onto the loop main's own part leaves). Errors (BadInput): a
// label either lacks, a sliver donor part, every merge error, and an invalid or
// self-intersecting result (check_tool_result).
Result<ToolResult> replace_part(const RiggedModel& main, const RiggedModel& donor, const std::string& label,
                                const ToolOptions& opts = {});

}  // namespace chimera
