// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/workflow/carried_clips_check.hpp"

#include <algorithm>

namespace chimera {

double CarriedClipsCheck::max_stretch() const {
  double m = 0;
  for (const auto& c : clips) m = std::max(m, c.carried.max_stretch);
  return m;
}

double CarriedClipsCheck::max_stretch_as_loaded() const {
  double m = 0;
  for (const auto& c : clips) m = std::max(m, c.as_loaded.max_stretch);
  return m;
}

int CarriedClipsCheck::over_limit() const {
  return static_cast<int>(std::count_if(clips.begin(), clips.end(), [&](const auto& c) { return c.carried.max_stretch > limit; }));
}

int CarriedClipsCheck::over_limit_as_loaded() const {
  return static_cast<int>(
      std::count_if(clips.begin(), clips.end(), [&](const auto& c) { return c.as_loaded.max_stretch > limit; }));
}

std::string CarriedClipsCheck::worst() const {
  auto it = std::max_element(clips.begin(), clips.end(),
                             [](const auto& a, const auto& b) { return a.carried.max_stretch < b.carried.max_stretch; });
  return it == clips.end() ? std::string() : it->clip;
}

nlohmann::json CarriedClipsCheck::to_json() const {
  nlohmann::json per = nlohmann::json::array();
  for (const auto& c : clips)
    per.push_back({{"clip", c.clip},
                   {"max_stretch", c.carried.max_stretch},
                   {"stretch_time_s", c.carried.stretch_time},
                   {"stretch_joint", c.carried.stretch_joint},
                   {"as_loaded_max_stretch", c.as_loaded.max_stretch}});
  return {{"clips", clips.size()},
          {"limit", limit},
          {"max_stretch", max_stretch()},
          {"worst", worst()},
          {"max_stretch_as_loaded", max_stretch_as_loaded()},
          {"over_limit", over_limit()},
          {"over_limit_as_loaded", over_limit_as_loaded()},
          {"per_clip", per}};
}

CarriedClipsCheck check_carried_clips(const RiggedModel& loaded, const RiggedModel& ingested, const SurfaceCheckOptions& opts) {
  CarriedClipsCheck out;
  out.limit = opts.max_stretch;
  for (const Clip& c : ingested.clips) {
    auto it = std::find_if(loaded.clips.begin(), loaded.clips.end(), [&](const Clip& l) { return l.name == c.name; });
    if (it == loaded.clips.end()) continue;
    out.clips.push_back({c.name, clip_surface_check(loaded, *it, opts), clip_surface_check(ingested, c, opts)});
  }
  return out;
}

}  // namespace chimera
