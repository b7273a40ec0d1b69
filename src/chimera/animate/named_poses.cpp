// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/animate/named_poses.hpp"

#include <cstdio>

namespace chimera {

namespace {

std::string pose_name(const std::string& clip, double t) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "@%.3f", t);
  return clip + buf;
}

}  // namespace

Result<std::vector<NamedPose>> sample_poses(const RiggedModel& m, const std::string& clip, int n, bool include_end) {
  const Clip* c = m.find_clip(clip);
  if (!c) {
    std::string names;
    for (const auto& k : m.clips) names += (names.empty() ? "" : ", ") + k.name;
    return bad_input("", "no clip named '" + clip + "' (clips: " + (names.empty() ? "none" : names) + ")");
  }
  if (n < 1) return bad_input("", "the number of samples must be at least 1, not " + std::to_string(n));
  const double d = c->duration();
  std::vector<NamedPose> out;
  for (int i = 0; i < n; ++i) {
    const double t = n == 1 ? 0.0 : include_end ? d * i / (n - 1) : d * i / n;
    out.push_back({pose_name(c->name, t), c->name, t, sample_clip(m.skeleton, *c, t)});
  }
  return out;
}

std::vector<NamedPose> named_poses(const RiggedModel& m, const NamedPoseOptions& opts) {
  std::vector<NamedPose> out;
  out.push_back({"rest", "", 0.0, rest_pose(m.skeleton)});
  for (const auto& c : m.clips) {
    auto p = sample_poses(m, c.name, opts.keys_per_clip);
    if (p) out.insert(out.end(), p->begin(), p->end());
  }
  return out;
}

}  // namespace chimera
