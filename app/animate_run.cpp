// SPDX-License-Identifier: GPL-3.0-or-later
#include "animate_run.hpp"

#include <set>

#include "chimera/animate/automatic_clip.hpp"
#include "chimera/animate/carry_clips.hpp"
#include "chimera/animate/gait.hpp"
#include "chimera/animate/retarget_bvh.hpp"
#include "chimera/animate/survey_motion.hpp"
#include "chimera/animate/wing_flap.hpp"
#include "chimera/io/load.hpp"

namespace chimera::app {

namespace {

Error in_file(Error e, const std::string& file) {
  if (e.file.empty()) e.file = file;
  return e;
}

void describe(const AutomaticClip& a, nlohmann::json& info) {
  if (a.mode != "walk" && a.mode != "trot") return;
  info["legs"] = a.legs;
  info["period_s"] = a.period;
  info["speed"] = a.speed;
  info["crouch"] = a.crouch;
  if (a.tail) info["tail"] = true;
  if (a.wings) info["wings"] = true;
}

}  // namespace

nlohmann::json surface_check_json(const SurfaceCheck& c) {
  return {{"clip", c.clip},
          {"samples", c.samples},
          {"max_stretch", c.max_stretch},
          {"stretch_time_s", c.stretch_time},
          {"stretch_joint", c.stretch_joint},
          {"bone_distance", c.bone_distance},
          {"bone_distance_height", c.bone_distance_height},
          {"bone_distance_time_s", c.bone_distance_time},
          {"bone_distance_joint", c.bone_distance_joint}};
}

Status check_animate_choice(const AnimateArgs& a) {
  const int modes = !a.clip.empty() + !a.bvh.empty() + !a.gait.empty() + a.flap + a.survey;
  if (modes > 1) return bad_input(a.in, "choose at most one of --clip, --bvh, --gait, --flap and --survey");
  if (!a.gait.empty() && a.gait != "walk" && a.gait != "trot")
    return bad_input(a.in, "--gait wants walk or trot, not '" + a.gait + "'");
  return {};
}

Result<Animation> compute_animation(const RiggedModel& m, const AnimateArgs& a) {
  if (Status s = check_animate_choice(a); !s) return s.error();
  if (!m.rigged()) return bad_input(a.in, "the model has no skeleton (ingest it first)");
  Animation out;
  nlohmann::json& info = out.info;
  auto carry = [&](const std::string& main_clip) -> Result<Clip> {
    CarryOptions co;
    co.main_clip = main_clip;
    auto c = carry_clips(m, co);
    if (!c) return c.error();
    info["main_clip"] = c->main_clip;
    info["sources"] = nlohmann::json::array();
    for (const auto& s : c->sources)
      info["sources"].push_back({{"source", s.source}, {"clip", s.clip}, {"source_duration_s", s.source_duration},
                                 {"time_scale", s.time_scale}, {"phase", s.phase}, {"joints", s.joints}});
    return std::move(c->clip);
  };
  Result<Clip> clip = bad_input(a.in, "nothing to animate");
  if (!a.clip.empty()) {
    out.mode = "clip";
    if (!m.find_clip(a.clip)) {
      std::string names;
      for (const auto& c : m.clips) names += (names.empty() ? "" : ", ") + c.name;
      return bad_input(a.in, "no clip named '" + a.clip + "' (clips: " + (names.empty() ? "none" : names) + ")");
    }
    clip = carry(a.clip);
  } else if (!a.bvh.empty()) {
    out.mode = "bvh";
    auto b = io::load_model_with_warnings(a.bvh);
    if (!b) return b.error();
    for (const auto& w : b->warnings) out.warnings.push_back(a.bvh + ": " + w);
    if (!b->warnings.empty()) info["bvh_warnings"] = b->warnings;
    auto rt = retarget_bvh(b->model, m);
    if (!rt) return in_file(rt.error(), a.bvh);
    info["mapped_joints"] = rt->mapped.size();
    info["root_scale"] = rt->scale;
    info["upper_body"] = rt->upper_body;
    if (!rt->root.empty()) info["root_joint"] = rt->root;
    const FootSlip& fs = rt->foot_slip;
    if (fs.stances > 0)
      info["foot_slip"] = {{"stances", fs.stances}, {"leg_lengths", fs.after_legs}, {"units", fs.after},
                           {"before_planting_leg_lengths", fs.before_legs}};
    clip = std::move(rt->clip);
  } else if (!a.gait.empty()) {
    out.mode = a.gait;
    auto g = gait_with_layers(m, a.gait == "walk" ? GaitKind::Walk : GaitKind::Trot);
    if (g) {
      describe(*g, info);
      clip = std::move(g->clip);
    } else {
      clip = g.error();
    }
  } else if (a.flap) {
    out.mode = "flap";
    clip = wing_flap(m);
  } else if (a.survey) {
    out.mode = "survey";
    clip = survey_motion(m);
  } else if (!m.clips.empty() || !m.source_clips.empty()) {
    out.mode = "carry";
    clip = carry("");
  } else {
    auto ac = automatic_clip(m);
    if (!ac) {
      Error e = ac.error();
      e.file = a.in;  // the library names the model; the user named this file
      return e;
    }
    out.mode = ac->mode;
    describe(*ac, info);
    clip = std::move(ac->clip);
  }
  if (!clip) return in_file(clip.error(), a.in);
  out.clip = std::move(*clip);
  SurfaceCheckOptions so;
  so.max_stretch = a.max_stretch;
  out.check = clip_surface_check(m, out.clip, so);
  if (!out.check.passed(so)) return in_file(surface_check_error(out.check, so), a.in);
  return out;
}

std::string add_clip_first(RiggedModel& m, Clip c) {
  std::set<std::string> names;
  for (const auto& k : m.clips) names.insert(k.name);
  const std::string base = c.name;
  for (int i = 1; names.count(c.name); ++i) c.name = base + "." + std::to_string(i);
  std::string name = c.name;
  m.clips.insert(m.clips.begin(), std::move(c));
  return name;
}

nlohmann::json animation_json(const Animation& a, const std::string& clip, const RiggedModel& m) {
  const Clip* c = m.find_clip(clip);
  nlohmann::json j{{"mode", a.mode}, {"clip", clip}, {"clips", m.clips.size()}};
  if (c) {
    j["duration_s"] = c->duration();
    j["channels"] = c->channels.size();
    j["keys"] = c->num_keys();
  }
  j.update(a.info);
  j["surface_check"] = surface_check_json(a.check);
  return j;
}

}  // namespace chimera::app
