// SPDX-License-Identifier: GPL-3.0-or-later
#include "fabricate_output.hpp"

#include <Eigen/Geometry>
#include <cctype>
#include <cmath>
#include <fstream>
#include <random>

#include "chimera/core/file.hpp"
#include "chimera/io/formats.hpp"
#include "chimera/io/threemf.hpp"

namespace chimera::app {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {
// +Y up (the repository frame) to +Z up (slicers): a quarter turn about x.
Mesh z_up(const Mesh& m) {
  Mesh out;
  out.F = m.F;
  out.V.resize(m.V.rows(), 3);
  out.V.col(0) = m.V.col(0);
  out.V.col(1) = -m.V.col(2);
  out.V.col(2) = m.V.col(1);
  return out;
}

Result<json> read_json(const std::string& path, const char* what) {
  std::ifstream in(path);
  if (!in) return bad_input(path, std::string("cannot read the ") + what + " file");
  try {
    return json::parse(in);
  } catch (const std::exception& e) {
    return bad_input(path, std::string("not JSON: ") + e.what());
  }
}

// Ground-plane (x, z) of the +Y-up frame as the (x, y) of the +Z-up files.
json ground(const Eigen::Vector2d& p) { return {p.x(), -p.y()}; }
json zvec(const Eigen::Vector3d& v) { return {v.x(), -v.z(), v.y()}; }

}  // namespace

Result<PoseSet> parse_poses(const json& j, const Skeleton& sk, const std::string& path) {
  if (!j.is_object() || !j.contains("poses") || !j["poses"].is_array() || j["poses"].empty())
    return bad_input(path, "wants {\"poses\": [{\"name\": ..., \"joints\": {NAME: {\"rotation\": [x,y,z,w]}}}]}");
  PoseSet ps;
  try {
    for (const auto& p : j["poses"]) {
      Pose pose = rest_pose(sk);
      if (!p.is_object()) return bad_input(path, "a pose is not an object");
      if (p.contains("joints"))
        for (const auto& [name, v] : p["joints"].items()) {
          const int k = sk.find(name);
          if (k < 0) return bad_input(path, "no joint named '" + name + "'");
          if (v.contains("rotation")) {
            const auto& r = v["rotation"];
            Eigen::Quaterniond q(r.at(3).get<double>(), r.at(0).get<double>(), r.at(1).get<double>(), r.at(2).get<double>());
            if (!(q.norm() > 0.5)) return bad_input(path, "joint '" + name + "': rotation is not a unit quaternion");
            pose[k].r = q.normalized();
          }
          if (v.contains("rotate_deg")) {  // turn from the rest rotation, x then y then z, local axes
            const auto& e = v["rotate_deg"];
            const double deg = M_PI / 180;
            pose[k].r = sk.joints[k].rest.r * Eigen::AngleAxisd(e.at(2).get<double>() * deg, Eigen::Vector3d::UnitZ()) *
                        Eigen::AngleAxisd(e.at(1).get<double>() * deg, Eigen::Vector3d::UnitY()) *
                        Eigen::AngleAxisd(e.at(0).get<double>() * deg, Eigen::Vector3d::UnitX());
          }
          if (v.contains("translation")) {
            const auto& t = v["translation"];
            pose[k].t = Eigen::Vector3d(t.at(0).get<double>(), t.at(1).get<double>(), t.at(2).get<double>());
          }
        }
      ps.key.push_back(pose);
      ps.names.push_back(p.value("name", "pose " + std::to_string(ps.key.size() - 1)));
    }
  } catch (const std::exception& e) {
    return bad_input(path, std::string("bad pose entry: ") + e.what());
  }
  ps.motion = ps.key;
  return ps;
}

Result<PoseSet> read_poses(const std::string& path, const Skeleton& sk) {
  auto j = read_json(path, "poses");
  if (!j) return j.error();
  return parse_poses(*j, sk, path);
}

Result<Pins> parse_pins(const json& j, const std::string& where) {
  const char* form = "wants {\"JOINT\": [[x, y, z], ...]} (pin directions, model rest frame)";
  if (!j.is_object()) return bad_input(where, form);
  Pins pins;
  for (const auto& [name, list] : j.items()) {
    if (!list.is_array() || list.empty()) return bad_input(where, "pins of '" + name + "': " + form);
    for (const auto& p : list) {
      if (!p.is_array() || p.size() != 3 || !p[0].is_number() || !p[1].is_number() || !p[2].is_number())
        return bad_input(where, "pins of '" + name + "': each pin is [x, y, z]");
      const Eigen::Vector3d v(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
      if (!v.allFinite() || v.norm() < 1e-9) return bad_input(where, "pins of '" + name + "': a pin is zero or not finite");
      pins[name].push_back(v.normalized());
    }
  }
  return pins;
}

Result<Pins> read_pins(const std::string& path) {
  auto j = read_json(path, "pins");
  if (!j) return j.error();
  return parse_pins(*j, path);
}

Result<PoseSet> choose_poses(const RiggedModel& m, const std::string& input, const std::string& clip,
                             const std::string& poses_file, int pose_count, KeyPoseChoice choice,
                             const Trace& trace) {
  if (!poses_file.empty()) return read_poses(poses_file, m.skeleton);
  const Clip* c = nullptr;
  if (!clip.empty()) {
    c = m.find_clip(clip);
    if (!c) return bad_input(input, "no clip named '" + clip + "'");
  } else if (!m.clips.empty()) {
    c = &m.clips.front();
  }
  if (!c) return bad_input(input, "the model has no clip; give poses with --poses FILE.json");
  if (pose_count < 1) return bad_input("", "--pose-count must be at least 1");
  return clip_poses(m, *c, pose_count, choice, trace);
}

json report_json(const FabricationResult& r, const FabricateOptions& o, const std::string& in) {
  json joints = json::array();
  for (const auto& j : r.joints) {
    json e{{"name", j.name}, {"label", j.label}, {"kept", j.keep}, {"reason", j.reason}, {"rho", j.rho},
           {"radius_mm", j.sphere.radius}, {"sphere_centre_mm", zvec(j.sphere.centre)}, {"section_mm2", j.section_area}};
    if (j.keep && j.parent_piece >= 0) {
      e["type"] = to_string(j.mechanism.type);
      e["type_set_by_user"] = j.mechanism.user_set;
      e["type_from"] = o.joint_types.count(j.name) ? "--joint" : o.pins.count(j.name) ? "pins" : "motion";
      if (auto it = o.pins.find(j.name); it != o.pins.end()) {
        json pins = json::array();
        for (const auto& p : it->second) pins.push_back({p.x(), p.y(), p.z()});
        e["pins_model_frame"] = pins;
      }
      e["axis"] = zvec(j.mechanism.axis);
      e["axis_dominance"] = j.mechanism.dominance;
      e["mechanism_radius_mm"] = j.site.radius;
      e["centre_mm"] = zvec(j.centre);
      e["clearance_mm"] = j.clearance;
      e["piece_gap_mm"] = j.piece_gap;
      e["wall_mm"] = j.wall;
      e["piece"] = r.pieces[j.piece].name;
      e["parent_piece"] = r.pieces[j.parent_piece].name;
      json lim = json::array();
      for (const auto& l : j.mechanism.limits)
        lim.push_back({{"axis", zvec(l.axis)}, {"min_deg", l.min_angle * 180 / M_PI}, {"max_deg", l.max_angle * 180 / M_PI}});
      e["rotation_limits"] = lim;
    }
    joints.push_back(e);
  }
  json poses = json::array();
  for (size_t k = 0; k < r.balance.poses.size(); ++k) {
    const auto& p = r.balance.poses[k];
    json poly = json::array();
    for (const auto& q : p.support) poly.push_back(ground(q));
    auto grounded = [&](Eigen::Vector3d c) {
      c.y() += p.ground_shift;
      return zvec(c);
    };
    poses.push_back({{"index", r.pose_ids[k]},
                     {"name", r.pose_names[k]},
                     {"file", "poses/pose_" + std::to_string(r.pose_ids[k]) + ".stl"},
                     {"support_polygon_mm", poly},
                     {"target_com_xy_mm", ground(p.target)},
                     {"tilt_to_rest_deg", r.tilt_deg[k]},
                     {"before", {{"com_mm", grounded(p.com_before)}, {"margin_mm", p.margin_before}}},
                     {"after", {{"com_mm", grounded(p.com_after)}, {"margin_mm", p.margin_after}}}});
  }
  json pieces = json::array();
  for (const auto& p : r.pieces)
    pieces.push_back({{"name", p.name}, {"file", "pieces/" + piece_file_name(p.name) + ".stl"}, {"volume_mm3", p.volume},
                      {"triangles", p.mesh.F.rows()}});
  json timings = json::object();
  for (const auto& [k, v] : r.timings) timings[k] = v;
  return {{"input", in},
          {"units", "mm, +Z up, resting on z = 0"},
          {"height_mm", o.height_mm},
          {"mm_per_model_unit", r.scale},
          {"parameters",
           {{"clearance_mm", o.joint.clearance},
            {"bump_radius_mm", o.joint.bump_radius},
            {"min_wall_mm", o.min_wall_mm},
            {"min_ball_radius_mm", o.min_ball_radius_mm},
            {"a_min_mm2", o.prune.min_area},
            {"contact_tolerance_mm", o.balance.contact_tolerance},
            {"min_margin_mm", o.balance.min_margin}}},
          {"joints", joints},
          {"pieces", pieces},
          {"poses", poses},
          {"carving",
           {{"voxel_mm", r.balance.voxel},
            {"candidates", r.balance.candidates},
            {"carved_voxels", r.balance.carved.size()},
            {"carved_volume_mm3", r.balance.carved_volume}}},
          {"measured", {{"min_clearance_mm", r.min_clearance}, {"min_wall_mm", r.min_wall}}},
          {"dropped_stray_volume_mm3", r.dropped_volume},
          {"seconds", timings}};
}

std::string piece_file_name(std::string s) {
  for (char& c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.')) c = '_';
  return s.empty() ? "piece" : s;
}

Result<json> write_fabrication(const FabricationResult& r, const FabricateOptions& o, const std::string& in,
                               const fs::path& out_dir, const std::function<Status(const fs::path&)>& extra) {
  const json rep = report_json(r, o, in);
  const fs::path out = fs::absolute(out_dir);
  std::error_code ec;
  if (!out.parent_path().empty()) fs::create_directories(out.parent_path(), ec);
  const fs::path tmp = out.parent_path() / (out.filename().string() + ".tmp-" + std::to_string(std::random_device{}()));
  auto fail = [&](const Error& e) -> Result<json> {
    fs::remove_all(tmp, ec);
    return e;
  };
  fs::create_directories(tmp / "pieces", ec);
  fs::create_directories(tmp / "poses", ec);
  if (ec) return fail(bad_input(out.string(), "cannot create the output directory: " + ec.message()));
  std::vector<Mesh> print;
  for (const auto& p : r.pieces) {
    RiggedModel pm;
    pm.mesh = z_up(p.mesh);
    if (auto s = io::write_stl(pm, tmp / "pieces" / (piece_file_name(p.name) + ".stl")); !s) return fail(s.error());
    print.push_back(pm.mesh);
  }
  // One object holding every piece: slicers drop each object onto the bed on its own, which
  // would take the assembly apart; printed in place, the pieces keep their joints' clearances.
  Mesh assembly;
  for (const auto& m : print) append_mesh(assembly, m);
  if (auto s = io::write_3mf_objects({assembly}, {"assembly"}, tmp / "print.3mf"); !s) return fail(s.error());
  for (size_t k = 0; k < r.posed.size(); ++k) {
    RiggedModel pm;
    pm.mesh = z_up(r.posed[k]);
    if (auto s = io::write_stl(pm, tmp / "poses" / ("pose_" + std::to_string(r.pose_ids[k]) + ".stl")); !s)
      return fail(s.error());
  }
  if (auto s = write_file_atomic(tmp / "report.json", rep.dump(2) + "\n"); !s) return fail(s.error());
  if (extra)
    if (auto s = extra(tmp); !s) return fail(s.error());
  if (fs::exists(out)) fs::remove_all(out, ec);
  fs::rename(tmp, out, ec);
  if (ec) return fail(internal_error(out.string(), "cannot move the output into place: " + ec.message()));
  return rep;
}

}  // namespace chimera::app
