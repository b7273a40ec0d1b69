// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/evolve/combine_bodies.hpp"

namespace chimera {

Result<ToolResult> combine_bodies(const RiggedModel& lower, const RiggedModel& upper, const ToolOptions& opts) {
  const CharacterClass lc = lower.meta.character_class;
  if (lc != CharacterClass::Quadruped && lc != CharacterClass::Bird)
    return bad_input(lower.meta.name, std::string("combine needs a quadruped or bird lower body, not ") + to_string(lc));
  if (upper.meta.character_class != CharacterClass::Humanoid)
    return bad_input(upper.meta.name,
                     std::string("combine needs a humanoid upper body, not ") + to_string(upper.meta.character_class));
  if (find_parts(upper.meta, "torso").empty()) return bad_input(upper.meta.name, "no torso");
  const std::string onto = !find_parts(lower.meta, "neck").empty() ? "neck" : "head";
  if (find_parts(lower.meta, onto).empty()) return bad_input(lower.meta.name, "no neck or head to replace");
  PartMergeOptions o = opts.merge;
  o.onto = onto;
  o.at_joint.clear();
  o.main_file = lower.meta.name;
  o.part_file = upper.meta.name;
  auto r = merge_part(lower, upper, "torso", o);
  if (!r) return r.error();
  ToolResult out{std::move(r->model), "combine", {"torso"}, "torso of " + upper.meta.name + " onto " + onto};
  if (Status s = check_tool_result(out.model, &lower.mesh, opts.recheck_intersections); !s) return s.error();
  rest_on_ground(out.model);
  return out;
}

}  // namespace chimera
