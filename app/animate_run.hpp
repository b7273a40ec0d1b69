// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// What `chimera animate` and the studio's animate job share: the clip a request asks for (its
// sources' motion carried over, a BVH retargeted, a gait, a wing flap, a survey, or the automatic
// choice), put first among the model's clips under a name no other clip has, and the JSON that
// describes it.
#include <string>

#include <nlohmann/json.hpp>

#include "chimera/animate/clip_surface_check.hpp"
#include "chimera/core/animation.hpp"
#include "chimera/core/model.hpp"
#include "chimera/core/status.hpp"
#include "cli.hpp"

namespace chimera::app {

struct Animation {
  Clip clip;
  std::string mode;  // clip, bvh, walk, trot, flap, survey, carry, or the automatic choice's mode
  nlohmann::json info = nlohmann::json::object();  // mode-specific: legs and period, sources, mapped joints
  SurfaceCheck check;  // the clip's surface check (animate/clip_surface_check.hpp), passed
  std::vector<std::string> warnings;  // "FILE: message" from reading the BVH, for the caller to print
};

// At most one of a.clip, a.bvh, a.gait, a.flap and a.survey; a.gait is walk or trot. Errors name a.in.
Status check_animate_choice(const AnimateArgs& a);

// The clip `a` asks for on the rigged model m (a.in is its file name in errors; a.bvh is loaded
// from disk and named in retargeting errors), surface checked on m's mesh: a clip stretching an
// edge past a.max_stretch is a BadInput error naming the clip, the time and the joint.
Result<Animation> compute_animation(const RiggedModel& m, const AnimateArgs& a);

// Puts c first in m.clips (viewers play the first), renamed NAME.1, NAME.2, ... when m already has
// a clip of its name. Returns the name it got.
std::string add_clip_first(RiggedModel& m, Clip c);

// A surface check as JSON: clip, samples, max_stretch, stretch_time_s, stretch_joint,
// bone_distance (model units), bone_distance_height (of the mesh's height), its time and joint.
nlohmann::json surface_check_json(const SurfaceCheck& c);

// {mode, clip, duration_s, channels, keys, clips, surface_check} plus the animation's info; clip is the name
// add_clip_first gave, m the model after it.
nlohmann::json animation_json(const Animation& a, const std::string& clip, const RiggedModel& m);

}  // namespace chimera::app
