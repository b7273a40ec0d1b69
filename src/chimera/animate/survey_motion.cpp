// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/animate/survey_motion.hpp"

#include <cmath>

#include "chimera/animate/limb_chains.hpp"
#include "chimera/animate/pose_clip.hpp"

namespace chimera {

Result<Clip> survey_motion(const RiggedModel& m, const SurveyOptions& o) {
  const Skeleton& s = m.skeleton;
  const auto look = limb_chains(s, {"neck", "head"});
  const auto arms = limb_chains(s, {"arm", "wing"});
  const auto tails = limb_chains(s, {"tail"});
  if (look.empty() && arms.empty() && tails.empty())
    return bad_input("", "survey: the skeleton has no head, neck, arm, wing or tail to move");
  const double deg = M_PI / 180.0;
  const Eigen::Vector3d up = Eigen::Vector3d::UnitY(), side = Eigen::Vector3d::UnitX();
  const std::vector<double> times = frame_times(o.period, o.fps);
  std::vector<std::vector<Trs>> poses;
  for (double t : times) {
    const double ph = 2 * M_PI * t / o.period;
    std::vector<Trs> local = rest_pose(s);
    auto turn = [&](int j, double angle, const Eigen::Vector3d& axis) {
      const auto G = global_transforms(s, local);
      rotate_in_model_space(s, G, j, Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis)), local);
    };
    // The turn is shared down the chain so a long neck curves instead of kinking at its root.
    for (const auto& c : look) {
      const double n = static_cast<double>(c.joints.size());
      for (size_t k = 0; k < c.joints.size(); ++k) {
        turn(c.joints[k], o.look_deg * deg * std::sin(ph) / n, up);
        if (c.family == "head") turn(c.joints[k], o.nod_deg * deg * std::sin(2 * ph) / n, side);
      }
    }
    // Left arm up while the head looks left (+X is the character's left), then the right one.
    for (const auto& c : arms) {
      if (c.joints.empty()) continue;
      const double w = std::max(0.0, c.side >= 0 ? std::sin(ph) : -std::sin(ph));
      // Forward (+Z) and up: about -X for both sides.
      turn(c.joints.front(), -o.arm_raise_deg * deg * w, side);
    }
    for (const auto& c : tails) {
      const double n = static_cast<double>(c.joints.size());
      for (int j : c.joints) turn(j, o.tail_deg * deg * std::sin(ph + M_PI / 2) / n, up);
    }
    poses.push_back(std::move(local));
  }
  return clip_from_poses(s, o.name, times, poses);
}

}  // namespace chimera
