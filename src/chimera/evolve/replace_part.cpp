// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/evolve/replace_part.hpp"

namespace chimera {

Result<ToolResult> replace_part(const RiggedModel& main, const RiggedModel& donor, const std::string& label,
                                const ToolOptions& opts) {
  const auto mine = find_parts(main.meta, label);
  const auto theirs = find_parts(donor.meta, label);
  if (mine.empty()) return bad_input(main.meta.name, "no part '" + label + "' to replace");
  if (theirs.empty()) return bad_input(donor.meta.name, "no part '" + label + "' to give");
  for (int p : theirs)
    if (std::string why = transplant_problem(donor, p, opts); !why.empty()) return bad_input(donor.meta.name, why);
  PartMergeOptions o = opts.merge;
  o.onto.clear();
  o.at_joint.clear();
  o.main_file = main.meta.name;
  o.part_file = donor.meta.name;
  auto r = merge_part(main, donor, label, o);
  if (!r) return r.error();
  ToolResult out{std::move(r->model), "replace", {label}, label + " of " + donor.meta.name};
  if (Status s = check_tool_result(out.model, &main.mesh, opts.recheck_intersections); !s) return s.error();
  rest_on_ground(out.model);
  return out;
}

}  // namespace chimera
