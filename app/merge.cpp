// SPDX-License-Identifier: GPL-3.0-or-later
#include <nlohmann/json.hpp>
#include <Eigen/Geometry>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <iostream>

#include "animate_run.hpp"
#include "chimera/animate/clip_surface_check.hpp"
#include "chimera/core/topology.hpp"
#include "chimera/io/load.hpp"
#include "chimera/io/save.hpp"
#include "chimera/merge/merge_part.hpp"
#include "cli.hpp"

namespace chimera::app {

namespace {

// "s,rx,ry,rz,tx,ty,tz": seven finite numbers, s > 0.
Status parse_transform(const std::string& spec, PartMergeOptions& o) {
  std::vector<double> v;
  size_t start = 0;
  while (start <= spec.size()) {
    const size_t end = std::min(spec.find(',', start), spec.size());
    const char* b = spec.data() + start;
    const char* e = spec.data() + end;
    while (b < e && *b == ' ') ++b;
    double x = 0;
    const auto [p, ec] = std::from_chars(b, e, x);
    if (ec != std::errc() || p != e || !std::isfinite(x))
      return bad_input("", "--transform wants s,rx,ry,rz,tx,ty,tz (7 numbers), got '" + spec + "'");
    v.push_back(x);
    start = end + 1;
  }
  if (v.size() != 7) return bad_input("", "--transform wants s,rx,ry,rz,tx,ty,tz (7 numbers), got '" + spec + "'");
  if (!(v[0] > 0)) return bad_input("", "--transform scale must be positive, got '" + spec + "'");
  o.user_scale = v[0];
  o.user_euler_deg = Eigen::Vector3d(v[1], v[2], v[3]);
  o.user_translation = Eigen::Vector3d(v[4], v[5], v[6]);
  return Status();
}

nlohmann::json quality_json(const SeamQuality& q) {
  return {{"faces", q.faces}, {"min_angle_deg", q.min_angle_deg}, {"mean_regularity", q.mean_regularity}};
}

nlohmann::json step_json(const PartMergeStep& s) {
  const MergeReport& r = s.report;
  const Eigen::Quaterniond q(s.placement.R);
  nlohmann::json j{
      {"part", s.part_label},
      {"placement",
       {{"scale", s.placement.s},
        {"rotation_xyzw", {q.x(), q.y(), q.z(), q.w()}},
        {"translation", {s.placement.t.x(), s.placement.t.y(), s.placement.t.z()}}}},
      {"part_vertices", s.part_vertices},
      {"part_faces", s.part_faces},
      {"part_joints", s.part_joints},
      {"removed_main_faces", s.removed_main_faces},
      {"loops", {{"main", s.main_loop_vertices}, {"part", s.part_loop_vertices}}},
      {"attach_joint", s.attach_joint},
      {"split_bone", s.split_bone},
      {"seam", quality_json(s.seam)},
      {"refined", s.refined},
      {"smoothed", s.smoothed},
      {"warped", s.warped},
      {"band_edges", s.max_band},
      {"weights",
       {{"seed_vertices", r.seed_vertices},
        {"dirty_vertices", r.dirty_vertices},
        {"region_vertices", r.region_vertices},
        {"dirty_joints", r.dirty_joints.size()},
        {"fell_back_to_full", r.fell_back_to_full}}},
      {"ms",
       {{"remove", s.remove_ms},
        {"place", s.place_ms},
        {"open_hole", s.hole_ms},
        {"surface", r.surface_ms},
        {"skeleton", r.skeleton_ms},
        {"carry", r.carry_ms},
        {"occluder", r.occluder_ms},
        {"dirty", r.dirty_ms},
        {"heat", r.heat_ms},
        {"merge_total", r.total_ms},
        {"naive_zip", s.naive_ms}}}};
  if (!s.onto_label.empty()) j["onto"] = s.onto_label;
  if (!s.at_joint.empty()) j["at"] = s.at_joint;
  if (s.naive_compared)
    j["naive_zip"] = {{"seam", quality_json(s.naive_seam)}, {"seam_intersections", s.naive_intersections}};
  return j;
}

}  // namespace

int run_merge(const MergeArgs& a) {
  PartMergeOptions o;
  o.onto = a.onto;
  o.at_joint = a.at;
  o.main_file = a.main;
  o.part_file = a.part_file;
  if (!a.transform.empty())
    if (Status s = parse_transform(a.transform, o); !s) return report(s.error());
  auto main = io::load_model(a.main);
  if (!main) return report(main.error());
  auto donor = io::load_model(a.part_file);
  if (!donor) return report(donor.error());
  auto merged = merge_part(*main, *donor, a.part, o);
  if (!merged) return report(merged.error());
  const RiggedModel& m = merged->model;
  // The clips the merged model carries (main's and the donors' source clips) keep the surface whole.
  auto checks = check_model_clips(m);
  if (!checks) {
    Error e = checks.error();
    e.file = a.main;
    return report(e);
  }
  if (Status s = io::save_model(m, a.out); !s) return report(s.error());

  const TopologyReport topo = analyze_topology(m.mesh.F, m.mesh.num_vertices());
  if (a.json) {
    nlohmann::json steps = nlohmann::json::array();
    for (const auto& s : merged->steps) steps.push_back(step_json(s));
    nlohmann::json j{{"main", a.main},
                     {"part_file", a.part_file},
                     {"part", a.part},
                     {"output", a.out},
                     {"vertices", m.mesh.num_vertices()},
                     {"triangles", m.mesh.num_faces()},
                     {"joints", m.skeleton.size()},
                     {"clips", m.clips.size()},
                     {"parts", m.meta.parts.size()},
                     {"closed", topo.closed()},
                     {"manifold", topo.manifold()},
                     {"components", topo.components},
                     {"steps", steps}};
    nlohmann::json sc = nlohmann::json::array();
    for (const SurfaceCheck& c : *checks) sc.push_back(surface_check_json(c));
    j["surface_check"] = sc;
    std::cout << j.dump(2) << "\n";
  } else {
    for (const auto& s : merged->steps) {
      std::printf("%s %s: seam %d faces, min angle %.1f deg, mean E_r %.3f", s.part_label.c_str(),
                  s.onto_label.empty() ? ("inserted at " + s.at_joint).c_str() : ("onto " + s.onto_label).c_str(),
                  s.seam.faces, s.seam.min_angle_deg, s.seam.mean_regularity);
      if (s.naive_compared)
        std::printf(" (naive zip: %.1f deg, %.3f)", s.naive_seam.min_angle_deg, s.naive_seam.mean_regularity);
      std::printf(", %.1f ms\n", s.report.total_ms);
    }
    std::printf("wrote %s (%d vertices, %d triangles, %d joints, %zu clips)\n", a.out.c_str(), m.mesh.num_vertices(),
                m.mesh.num_faces(), m.skeleton.size(), m.clips.size());
  }
  return kExitOk;
}

}  // namespace chimera::app
