// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/animate/tail_sway.hpp"

#include <cmath>

#include "chimera/animate/limb_chains.hpp"
#include "chimera/animate/pose_clip.hpp"

namespace chimera {

Result<Clip> tail_sway(const RiggedModel& m, const TailSwayOptions& o) {
  const Skeleton& s = m.skeleton;
  const auto tails = limb_chains(s, {"tail"});
  if (tails.empty()) return bad_input("", "tail sway: the skeleton has no tail (no joint labelled tail)");
  const std::vector<double> times = frame_times(o.period * std::max(o.cycles, 1), o.fps);
  std::vector<std::vector<Trs>> poses;
  for (double t : times) {
    std::vector<Trs> local = rest_pose(s);
    for (const auto& c : tails)
      for (size_t k = 0; k < c.joints.size(); ++k) {
        const double a = o.amplitude_deg * M_PI / 180.0 * std::sin(2 * M_PI * (t / o.period - o.lag * static_cast<double>(k)));
        const auto G = global_transforms(s, local);
        rotate_in_model_space(s, G, c.joints[k], Eigen::Quaterniond(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY())), local);
      }
    poses.push_back(std::move(local));
  }
  return clip_from_poses(s, o.name, times, poses);
}

}  // namespace chimera
