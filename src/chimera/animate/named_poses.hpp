// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Named static poses for fabrication previews and the multi-pose analyses of section 5: the rest
// pose and key frames of each clip.
#include <string>
#include <vector>

#include "chimera/core/model.hpp"
#include "chimera/core/status.hpp"

namespace chimera {

struct NamedPose {
  std::string name;   // "rest", or "CLIP@SECONDS"
  std::string clip;   // empty for rest
  double time = 0.0;  // s
  std::vector<Trs> local;  // #J local transforms
};

// n poses of the clip at t_i = i * duration / n (a looping clip's last frame repeats its first),
// or t_i = i * duration / (n - 1) when include_end. n = 1 gives t = 0. Errors (BadInput): no
// clip of that name, n < 1.
Result<std::vector<NamedPose>> sample_poses(const RiggedModel& m, const std::string& clip, int n, bool include_end = false);

struct NamedPoseOptions {
  int keys_per_clip = 4;  // ours: the contact, passing and two in-between frames of a gait cycle
};

// "rest" then keys_per_clip poses of every clip, in clip order.
std::vector<NamedPose> named_poses(const RiggedModel& m, const NamedPoseOptions& opts = {});

}  // namespace chimera
