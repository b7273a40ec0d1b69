// SPDX-License-Identifier: GPL-3.0-or-later
// chimera animate: gives a rigged creature a clip - its sources' motion carried over, a BVH
// retargeted, a procedural gait or a wing flap - and writes it as the file's first animation.
// The clip itself comes from app/animate_run.cpp, which the studio's animate job calls too.
#include <nlohmann/json.hpp>
#include <cstdio>
#include <iostream>

#include "animate_run.hpp"
#include "chimera/io/load.hpp"
#include "chimera/io/save.hpp"
#include "cli.hpp"

namespace chimera::app {

int run_animate(const AnimateArgs& a) {
  if (Status s = check_animate_choice(a); !s) return report(s.error());
  auto r = io::load_model(a.in);
  if (!r) return report(r.error());
  RiggedModel m = std::move(r.value());
  auto anim = compute_animation(m, a);
  if (!anim) return report(anim.error());
  const std::string name = add_clip_first(m, anim->clip);
  if (Status s = io::save_model(m, a.out); !s) return report(s.error());
  for (const auto& w : anim->warnings) std::fprintf(stderr, "chimera: warning: %s\n", w.c_str());

  if (a.json) {
    nlohmann::json j = animation_json(*anim, name, m);
    j["input"] = a.in;
    j["output"] = a.out;
    std::cout << j.dump(2) << "\n";
  } else {
    const Clip& c = m.clips.front();
    std::printf("wrote %s: clip '%s' (%s, %.2f s, %zu joints animated; largest edge stretch %.2fx at %.2f s)\n",
                a.out.c_str(), c.name.c_str(), anim->mode.c_str(), c.duration(), c.channels.size(),
                anim->check.max_stretch, anim->check.stretch_time);
  }
  return kExitOk;
}

}  // namespace chimera::app
