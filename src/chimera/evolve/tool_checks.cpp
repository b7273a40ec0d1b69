// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/evolve/tool_checks.hpp"

#include <algorithm>
#include <array>

#include "chimera/core/geometry.hpp"
#include "chimera/core/self_intersection.hpp"
#include "chimera/core/similarity.hpp"
#include "chimera/core/skin.hpp"
#include "chimera/core/topology.hpp"
#include "chimera/merge/place_part.hpp"

namespace chimera {

ToolOptions::ToolOptions() { merge.compare_naive = false; }

std::string label_family(const std::string& label) {
  const auto n = label.size();
  if (n > 2 && label[n - 2] == '.' && (label[n - 1] == 'L' || label[n - 1] == 'R')) return label.substr(0, n - 2);
  return label;
}

namespace {
double max_loop_radius(const RiggedModel& m, const std::string& label) {
  double r = 0;
  for (const Part& p : m.meta.parts)
    if (p.label == label)
      for (const auto& loop : p.boundary_loops)
        if (loop.size() >= 3) r = std::max(r, loop_frame(m.mesh, loop).radius);
  return r;
}
}  // namespace

double body_girth(const RiggedModel& m) {
  double r = max_loop_radius(m, "torso");
  if (r <= 0) r = max_loop_radius(m, "hips");
  if (r <= 0) r = 0.05 * bounding_box(m.mesh.V).diagonal();
  return r;
}

std::string transplant_problem(const RiggedModel& m, int p, const ToolOptions& opts) {
  const Part& part = m.meta.parts[p];
  size_t loop = 0;
  for (const auto& l : part.boundary_loops) loop = std::max(loop, l.size());
  if (static_cast<int>(loop) < opts.min_loop_vertices)
    return "part '" + part.label + "' meets its body along only " + std::to_string(loop) + " vertices";
  double area = 0;
  for (int f : part.faces) {
    if (f < 0 || f >= m.mesh.num_faces()) continue;
    const Eigen::Vector3d a = m.mesh.V.row(m.mesh.F(f, 0)), b = m.mesh.V.row(m.mesh.F(f, 1)),
                          c = m.mesh.V.row(m.mesh.F(f, 2));
    area += 0.5 * (b - a).cross(c - a).norm();
  }
  const double total = surface_area(m.mesh.V, m.mesh.F);
  if (total <= 0 || area < opts.min_area_fraction * total)
    return "part '" + part.label + "' is a sliver (" + std::to_string(total > 0 ? area / total : 0.0) +
           " of the surface)";
  return "";
}

void rest_on_ground(RiggedModel& m) {
  if (m.mesh.num_vertices() == 0) return;
  const double y = m.mesh.V.col(1).minCoeff();
  transform_model(m, 1.0, Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, -y, 0));
}

std::vector<int> changed_faces(const Mesh& before, const Mesh& after) {
  std::vector<std::array<double, 3>> known(before.num_vertices());
  for (int v = 0; v < before.num_vertices(); ++v) known[v] = {before.V(v, 0), before.V(v, 1), before.V(v, 2)};
  std::sort(known.begin(), known.end());
  std::vector<char> moved(after.num_vertices());
  for (int v = 0; v < after.num_vertices(); ++v)
    moved[v] = !std::binary_search(known.begin(), known.end(),
                                   std::array<double, 3>{after.V(v, 0), after.V(v, 1), after.V(v, 2)});
  std::vector<int> out;
  for (int f = 0; f < after.num_faces(); ++f)
    if (moved[after.F(f, 0)] || moved[after.F(f, 1)] || moved[after.F(f, 2)]) out.push_back(f);
  return out;
}

Status check_tool_result(const RiggedModel& m, const Mesh* before, bool intersections) {
  if (std::string p = validate_model(m); !p.empty()) return bad_input("", "invalid result: " + p);
  if (!m.rigged()) return bad_input("", "result has no skeleton");
  const TopologyReport t = analyze_topology(m.mesh.F, m.mesh.num_vertices());
  if (!t.closed() || !t.manifold() || !t.oriented() || t.components != 1)
    return bad_input("", "result is not one closed oriented 2-manifold (" + std::to_string(t.components) +
                             " components, " + std::to_string(t.boundary_edges) + " boundary edges, " +
                             std::to_string(t.nonmanifold_edges + t.nonmanifold_vertices) + " non-manifold)");
  if (m.weights.rows() != m.mesh.num_vertices()) return bad_input("", "result weights have the wrong size");
  if (std::string w = validate_weights(m.weights); !w.empty()) return bad_input("", "result weights: " + w);
  if (!intersections) return {};
  const auto hits = before ? self_intersecting_faces(m.mesh.V, m.mesh.F, changed_faces(*before, m.mesh), 1)
                           : self_intersecting_faces(m.mesh.V, m.mesh.F, 1);
  if (!hits.empty())
    return bad_input("", "parts intersect each other (faces " + std::to_string(hits[0].first) + " and " +
                             std::to_string(hits[0].second) + ")");
  return {};
}

}  // namespace chimera
