// SPDX-License-Identifier: GPL-3.0-or-later
// chimera animate: gives a rigged creature a clip - its sources' motion carried over, a BVH
// retargeted, a procedural gait or a wing flap - and writes it as the file's first animation.
#include <nlohmann/json.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <set>

#include "chimera/animate/automatic_clip.hpp"
#include "chimera/animate/carry_clips.hpp"
#include "chimera/animate/gait.hpp"
#include "chimera/animate/retarget_bvh.hpp"
#include "chimera/animate/survey_motion.hpp"
#include "chimera/animate/wing_flap.hpp"
#include "chimera/io/load.hpp"
#include "chimera/io/save.hpp"
#include "cli.hpp"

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

Result<Clip> gait_clip(const RiggedModel& m, GaitKind kind, nlohmann::json& info) {
  auto g = gait_with_layers(m, kind);
  if (!g) return g.error();
  describe(*g, info);
  return std::move(g->clip);
}

}  // namespace

int run_animate(const AnimateArgs& a) {
  const int modes = !a.clip.empty() + !a.bvh.empty() + !a.gait.empty() + a.flap + a.survey;
  if (modes > 1) return report(bad_input(a.in, "choose at most one of --clip, --bvh, --gait, --flap and --survey"));
  if (!a.gait.empty() && a.gait != "walk" && a.gait != "trot")
    return report(bad_input(a.in, "--gait wants walk or trot, not '" + a.gait + "'"));
  auto r = io::load_model(a.in);
  if (!r) return report(r.error());
  RiggedModel m = std::move(r.value());
  if (!m.rigged()) return report(bad_input(a.in, "the model has no skeleton (ingest it first)"));

  nlohmann::json info = nlohmann::json::object();
  Result<Clip> clip = bad_input(a.in, "nothing to animate");
  std::string mode;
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
  if (!a.clip.empty()) {
    mode = "clip";
    if (!m.find_clip(a.clip)) {
      std::string names;
      for (const auto& c : m.clips) names += (names.empty() ? "" : ", ") + c.name;
      return report(bad_input(a.in, "no clip named '" + a.clip + "' (clips: " + (names.empty() ? "none" : names) + ")"));
    }
    clip = carry(a.clip);
  } else if (!a.bvh.empty()) {
    mode = "bvh";
    auto b = io::load_model(a.bvh);
    if (!b) return report(b.error());
    auto rt = retarget_bvh(*b, m);
    if (!rt) return report(in_file(rt.error(), a.bvh));
    info["mapped_joints"] = rt->mapped.size();
    info["root_scale"] = rt->scale;
    info["upper_body"] = rt->upper_body;
    clip = std::move(rt->clip);
  } else if (!a.gait.empty()) {
    mode = a.gait;
    clip = gait_clip(m, a.gait == "walk" ? GaitKind::Walk : GaitKind::Trot, info);
  } else if (a.flap) {
    mode = "flap";
    clip = wing_flap(m);
  } else if (a.survey) {
    mode = "survey";
    clip = survey_motion(m);
  } else if (!m.clips.empty() || !m.source_clips.empty()) {
    mode = "carry";
    clip = carry("");
  } else {
    auto ac = automatic_clip(m);
    if (!ac) {
      Error e = ac.error();
      e.file = a.in;  // the library names the model; the user named this file
      return report(e);
    }
    mode = ac->mode;
    describe(*ac, info);
    clip = std::move(ac->clip);
  }
  if (!clip) return report(in_file(clip.error(), a.in));

  // The new clip goes first (viewers play the first), with a name no other clip has.
  Clip c = std::move(*clip);
  std::set<std::string> names;
  for (const auto& k : m.clips) names.insert(k.name);
  const std::string base = c.name;
  for (int i = 1; names.count(c.name); ++i) c.name = base + "." + std::to_string(i);
  m.clips.insert(m.clips.begin(), c);
  if (Status s = io::save_model(m, a.out); !s) return report(s.error());

  if (a.json) {
    nlohmann::json j{{"input", a.in}, {"output", a.out}, {"mode", mode}, {"clip", c.name}, {"duration_s", c.duration()},
                     {"channels", c.channels.size()}, {"keys", c.num_keys()}, {"clips", m.clips.size()}};
    j.update(info);
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf("wrote %s: clip '%s' (%s, %.2f s, %zu joints animated)\n", a.out.c_str(), c.name.c_str(), mode.c_str(),
                c.duration(), c.channels.size());
  }
  return kExitOk;
}

}  // namespace chimera::app
