// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/animate/automatic_clip.hpp"

#include "chimera/animate/carry_clips.hpp"
#include "chimera/animate/layer_clips.hpp"
#include "chimera/animate/limb_chains.hpp"
#include "chimera/animate/tail_sway.hpp"
#include "chimera/animate/wing_flap.hpp"

namespace chimera {

Result<AutomaticClip> gait_with_layers(const RiggedModel& m, GaitKind kind) {
  GaitOptions go;
  go.kind = kind;
  auto g = gait(m, go);
  if (!g) return g.error();
  AutomaticClip out;
  out.mode = kind == GaitKind::Walk ? "walk" : "trot";
  out.legs = static_cast<int>(g->legs.size());
  out.period = g->period;
  out.speed = g->speed;
  out.crouch = g->crouch;
  std::vector<Clip> layers;
  TailSwayOptions to;
  to.period = g->period;
  if (auto t = tail_sway(m, to)) {
    layers.push_back(std::move(*t));
    out.tail = true;
  }
  WingFlapOptions wo;
  wo.period = g->period / 2;
  wo.cycles = 2;
  wo.amplitude_deg = 10;  // wings folded-ish while walking: a small beat, not flight
  if (auto w = wing_flap(m, wo)) {
    layers.push_back(std::move(*w));
    out.wings = true;
  }
  out.clip = layer_clips(g->clip, layers);
  return out;
}

Result<AutomaticClip> automatic_clip(const RiggedModel& m) {
  if (!m.rigged()) return bad_input(m.meta.name, "the model has no skeleton (ingest it first)");
  AutomaticClip out;
  if (!m.clips.empty() || !m.source_clips.empty()) {
    auto c = carry_clips(m);
    if (!c) return c.error();
    out.clip = std::move(c->clip);
    out.mode = "carry";
    return out;
  }
  if (!limb_chains(m.skeleton, leg_families()).empty()) return gait_with_layers(m, GaitKind::Walk);
  const bool wings = !limb_chains(m.skeleton, {"wing"}).empty();
  if (!wings && limb_chains(m.skeleton, {"tail"}).empty())
    return bad_input(m.meta.name,
                     "nothing to animate: no clip, no source clip and no joint labelled leg, wing or tail");
  auto c = wings ? wing_flap(m) : tail_sway(m);
  if (!c) return c.error();
  out.clip = std::move(*c);
  out.mode = wings ? "flap" : "tail_sway";
  return out;
}

}  // namespace chimera
