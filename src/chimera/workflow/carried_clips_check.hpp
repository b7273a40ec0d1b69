// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The surface check of the clips a model carries through ingest: each clip as the artist's model
// plays it (as loaded) and as the repository's entry plays it (repaired, normalized, its skin cut
// to the glb's 4 influences), so that a user sees both a torn artist clip and any tear ingest
// added. Shared by `chimera ingest` and the studio's ingest job (workflow layer: it uses ingest's
// output and animate's check).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "chimera/animate/clip_surface_check.hpp"
#include "chimera/core/model.hpp"

namespace chimera {

struct CarriedClipCheck {
  std::string clip;
  SurfaceCheck as_loaded;  // on the artist's model
  SurfaceCheck carried;    // on the ingested model
};

struct CarriedClipsCheck {
  std::vector<CarriedClipCheck> clips;
  double limit = SurfaceCheckOptions{}.max_stretch;
  double max_stretch() const;           // the largest carried stretch (0 without clips)
  double max_stretch_as_loaded() const;
  int over_limit() const;               // carried clips over the limit
  int over_limit_as_loaded() const;
  std::string worst() const;            // the clip with the largest carried stretch ("" without clips)
  // {"clips", "limit", "max_stretch", "worst", "max_stretch_as_loaded", "over_limit",
  //  "over_limit_as_loaded", "per_clip": [{"clip", "max_stretch", "stretch_time_s",
  //  "stretch_joint", "as_loaded_max_stretch"}]}
  nlohmann::json to_json() const;
};

// `loaded` and `ingested` carry the same clips in the same order (ingest keeps them); a clip
// missing from either is skipped.
CarriedClipsCheck check_carried_clips(const RiggedModel& loaded, const RiggedModel& ingested,
                                      const SurfaceCheckOptions& opts = {});

}  // namespace chimera
