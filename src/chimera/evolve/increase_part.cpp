// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/evolve/increase_part.hpp"

#include <algorithm>

#include "chimera/core/skeleton.hpp"
#include "chimera/merge/place_part.hpp"

namespace chimera {

Result<ToolResult> increase_part(const RiggedModel& m, const std::string& label, int copies, const ToolOptions& opts,
                                 const IncreaseOptions& inc) {
  if (copies < 1 || copies > 2) return bad_input(m.meta.name, "increase makes 1 or 2 copies");
  const auto parts = find_parts(m.meta, label);
  if (parts.empty()) return bad_input(m.meta.name, "no part '" + label + "' to copy");
  const Part& first = m.meta.parts[parts[0]];
  if (first.joints.empty()) return bad_input(m.meta.name, "part '" + label + "' has no joints");
  for (int p : parts)
    if (std::string why = transplant_problem(m, p, opts); !why.empty()) return bad_input(m.meta.name, why);
  double radius = 0;
  for (const auto& l : first.boundary_loops)
    if (l.size() >= 3) radius = std::max(radius, loop_frame(m.mesh, l).radius);
  const auto G = rest_global_transforms(m.skeleton);
  auto pos = [&](int j) -> Eigen::Vector3d { return G[j].block<3, 1>(0, 3); };
  const int root = first.joints[0];
  const int attach = m.skeleton.joints[root].parent >= 0 ? m.skeleton.joints[root].parent : root;
  std::vector<Eigen::Vector3d> taken{pos(attach)};
  const double spacing = inc.min_spacing_radii * radius;

  RiggedModel current = m;
  std::vector<std::string> used;
  for (int c = 0; c < copies; ++c) {
    std::vector<std::pair<double, int>> candidates;
    for (int j = 0; j < m.skeleton.size(); ++j) {
      const std::string& l = m.skeleton.joints[j].label;
      if (l != "hips" && l != "torso") continue;
      double d = 1e300;
      for (const auto& t : taken) d = std::min(d, (pos(j) - t).norm());
      if (d >= spacing) candidates.push_back({(pos(j) - pos(attach)).norm(), j});
    }
    std::sort(candidates.begin(), candidates.end());
    if (candidates.empty())
      return bad_input(m.meta.name, "no spine joint " + std::to_string(spacing) + " or more from the " + label +
                                        " for copy " + std::to_string(c + 1));
    Error last = bad_input(m.meta.name, "no site");
    bool placed = false;
    for (int k = 0; k < std::min<int>(inc.max_tries, candidates.size()) && !placed; ++k) {
      const int j = candidates[k].second;
      PartMergeOptions o = opts.merge;
      o.onto.clear();
      o.at_joint = m.skeleton.joints[j].name;
      o.scale_to_body = false;  // the same body: the copy keeps the original's size
      o.main_file = m.meta.name;
      o.part_file = m.meta.name;
      auto r = merge_part(current, m, label, o);
      if (!r) {
        last = r.error();
        continue;
      }
      if (Status s = check_tool_result(r->model, &current.mesh, opts.recheck_intersections); !s) {
        last = s.error();
        continue;
      }
      current = std::move(r->model);
      taken.push_back(pos(j));
      used.push_back(o.at_joint);
      placed = true;
    }
    if (!placed) return last;
  }
  std::string detail = std::to_string(copies + 1) + "x " + label + " at";
  for (const auto& u : used) detail += " " + u;
  ToolResult out{std::move(current), "increase", {label}, detail};
  rest_on_ground(out.model);  // every copy was checked as it was merged
  return out;
}

}  // namespace chimera
