// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/evolve/insert_part.hpp"

#include <algorithm>

#include "chimera/core/skeleton.hpp"

namespace chimera {

int insert_joint(const RiggedModel& m, const std::string& family) {
  const auto& J = m.skeleton.joints;
  if (family == "tail" || family == "leg" || family == "hindleg") {
    const auto G = rest_global_transforms(m.skeleton);
    int best = -1;
    for (int j = 0; j < static_cast<int>(J.size()); ++j)
      if (J[j].label == "hips" && (best < 0 || G[j](2, 3) < G[best](2, 3))) best = j;
    return best;
  }
  // Parents precede children, so the last torso joint is the top of the spine.
  for (int j = static_cast<int>(J.size()) - 1; j >= 0; --j)
    if (J[j].label == "torso") return j;
  return -1;
}

Result<ToolResult> insert_part(const RiggedModel& main, const RiggedModel& donor, const std::string& label,
                               const ToolOptions& opts) {
  const std::string family = label_family(label);
  if (!find_parts(main.meta, family).empty()) return bad_input(main.meta.name, "already has a " + family);
  const auto theirs = find_parts(donor.meta, label);
  if (theirs.empty()) return bad_input(donor.meta.name, "no part '" + label + "' to give");
  for (int p : theirs)
    if (std::string why = transplant_problem(donor, p, opts); !why.empty()) return bad_input(donor.meta.name, why);
  const int at = insert_joint(main, family);
  if (at < 0) return bad_input(main.meta.name, "no joint to attach a " + family + " at");
  PartMergeOptions o = opts.merge;
  o.onto.clear();
  o.at_joint = main.skeleton.joints[at].name;
  o.scale_to_body = false;
  const double dg = body_girth(donor), mg = body_girth(main);
  o.user_scale *= std::clamp(dg > 0 ? mg / dg : 1.0, opts.min_scale, opts.max_scale);
  o.main_file = main.meta.name;
  o.part_file = donor.meta.name;
  auto r = merge_part(main, donor, label, o);
  if (!r) return r.error();
  ToolResult out{std::move(r->model), "insert", {label}, label + " of " + donor.meta.name + " at " + o.at_joint};
  if (Status s = check_tool_result(out.model, &main.mesh, opts.recheck_intersections); !s) return s.error();
  rest_on_ground(out.model);
  return out;
}

}  // namespace chimera
