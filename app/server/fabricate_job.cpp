// SPDX-License-Identifier: GPL-3.0-or-later
#include "fabricate_job.hpp"

#include <cmath>
#include <set>

#include "../trace_sink.hpp"

namespace chimera::studio {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {
Result<double> positive(const json& body, const char* key, double fallback) {
  if (!body.contains(key)) return fallback;
  const json& v = body[key];
  if (!v.is_number() || !(v.get<double>() > 0) || !std::isfinite(v.get<double>()))
    return bad_input("", std::string("\"") + key + "\" must be a positive number");
  return v.get<double>();
}

Status known_joint(const RiggedModel& m, const std::string& n, const char* field) {
  if (m.skeleton.find(n) < 0) return bad_input("", std::string("\"") + field + "\": no joint named '" + n + "'");
  return {};
}
}  // namespace

Result<FabricateRequest> parse_fabricate_request(const json& body, const RiggedModel& model) {
  FabricateRequest rq;
  rq.name = body.value("name", "");
  FabricateOptions& o = rq.options;
  auto h = positive(body, "height_mm", o.height_mm);
  if (!h) return h.error();
  auto c = positive(body, "clearance_mm", o.joint.clearance);
  if (!c) return c.error();
  o.height_mm = *h;
  o.joint.clearance = *c;
  json params = {{"name", rq.name}, {"height_mm", o.height_mm}, {"clearance_mm", o.joint.clearance}};
  if (body.contains("joints")) {
    if (!body["joints"].is_object()) return bad_input("", "\"joints\" must be {NAME: \"ball\"|\"hinge\"}");
    for (const auto& [n, t] : body["joints"].items()) {
      if (auto s = known_joint(model, n, "joints"); !s) return s.error();
      const auto type = t.is_string() ? parse_joint_type(t.get<std::string>()) : std::nullopt;
      if (!type) return bad_input("", "\"joints\": " + n + " wants \"ball\" or \"hinge\"");
      o.joint_types[n] = *type;
    }
    params["joints"] = body["joints"];
  }
  if (body.contains("keep")) {
    if (!body["keep"].is_array()) return bad_input("", "\"keep\" must be an array of joint names");
    for (const auto& n : body["keep"]) {
      if (!n.is_string()) return bad_input("", "\"keep\" must be an array of joint names");
      if (auto s = known_joint(model, n, "keep"); !s) return s.error();
      o.keep_joints.push_back(n);
    }
    params["keep"] = body["keep"];
  }
  if (body.contains("pins")) {
    auto pins = app::parse_pins(body["pins"], "pins");
    if (!pins) return bad_input("", pins.error().message);
    for (const auto& [n, p] : *pins)
      if (auto s = known_joint(model, n, "pins"); !s) return s.error();
    o.pins = std::move(*pins);
    params["pins"] = body["pins"];
  }
  if (body.contains("drop_poses")) {
    if (!body["drop_poses"].is_array()) return bad_input("", "\"drop_poses\" must be an array of pose indices");
    for (const auto& k : body["drop_poses"]) {
      if (!k.is_number_integer()) return bad_input("", "\"drop_poses\" must be an array of pose indices");
      o.drop_poses.push_back(k.get<int>());
    }
    params["drop_poses"] = body["drop_poses"];
  }
  if (body.contains("poses") && body.contains("clip")) return bad_input("", "give \"clip\" or \"poses\", not both");
  if (body.contains("poses")) {
    auto p = app::parse_poses(body["poses"], model.skeleton, "poses");
    if (!p) return bad_input("", p.error().message);
    rq.poses = std::move(*p);
    params["poses"] = rq.poses.names;
  } else {
    if (body.contains("clip") && !body["clip"].is_string()) return bad_input("", "\"clip\" must be a clip name");
    int count = 3;
    if (body.contains("pose_count")) {
      if (!body["pose_count"].is_number_integer() || body["pose_count"].get<int>() < 1 || body["pose_count"].get<int>() > 32)
        return bad_input("", "\"pose_count\" must be an integer from 1 to 32");
      count = body["pose_count"];
    }
    const std::string clip = body.value("clip", "");
    auto p = app::choose_poses(model, rq.name, clip, "", count);
    if (!p) return bad_input("", p.error().message);
    rq.poses = std::move(*p);
    params["clip"] = clip.empty() ? (model.clips.empty() ? "" : model.clips.front().name) : clip;
    params["pose_count"] = count;
  }
  for (int k : o.drop_poses)
    if (k < 0 || k >= static_cast<int>(rq.poses.key.size()))
      return bad_input("", "\"drop_poses\": " + std::to_string(k) + " is not a pose (there are " +
                               std::to_string(rq.poses.key.size()) + ", 0-based)");
  rq.params = params;
  return rq;
}

Result<json> run_fabricate_job(const JobContext& ctx, const RiggedModel& model, const FabricateRequest& rq,
                               const fs::path& glb, const fs::path& out_dir, const std::string& url_prefix) {
  FabricateOptions o = rq.options;
  o.trace = app::stderr_trace_if("CHIMERA_DEBUG_FABRICATE");
  // The library's fractions cover the computation; writing the files takes the last few percent.
  o.progress = [&ctx](double fraction, const std::string& step) {
    ctx.check_cancel();  // throws: fabricate_model stops and returns an error
    ctx.progress(0.95 * fraction, step);
  };
  ctx.check_cancel();
  auto r = fabricate_model(model, rq.poses, o);
  ctx.check_cancel();  // a stop we asked for is a cancel, not a failure
  if (!r) {
    Error e = r.error();
    if (e.file.empty()) e.file = rq.name;
    return e;
  }
  ctx.progress(0.95, "write");
  const std::string glb_name = app::piece_file_name(rq.name) + ".glb";
  auto rep = app::write_fabrication(*r, o, rq.name, out_dir, [&](const fs::path& tmp) -> Status {
    std::error_code ec;
    fs::copy_file(glb, tmp / glb_name, fs::copy_options::overwrite_existing, ec);
    if (ec) return internal_error(glb.string(), "cannot copy the creature's glb: " + ec.message());
    return {};
  });
  if (!rep) return rep.error();
  json pieces = json::array(), poses = json::array();
  for (const auto& p : (*rep)["pieces"]) pieces.push_back({{"name", p["name"]}, {"url", url_prefix + p["file"].get<std::string>()}});
  for (const auto& p : (*rep)["poses"]) poses.push_back({{"index", p["index"]}, {"name", p["name"]}, {"url", url_prefix + p["file"].get<std::string>()}});
  return json{{"name", rq.name},
              {"report", *rep},
              {"files",
               {{"print_3mf", url_prefix + "print.3mf"},
                {"report", url_prefix + "report.json"},
                {"glb", url_prefix + glb_name},
                {"pieces", pieces},
                {"poses", poses}}}};
}

}  // namespace chimera::studio
