// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/animate/wing_flap.hpp"

#include <cmath>

#include "chimera/animate/limb_chains.hpp"
#include "chimera/animate/pose_clip.hpp"

namespace chimera {

Result<Clip> wing_flap(const RiggedModel& m, const WingFlapOptions& o) {
  const Skeleton& s = m.skeleton;
  const auto wings = limb_chains(s, {"wing"});
  if (wings.empty()) return bad_input("", "flap: the skeleton has no wings (no joint labelled wing.L or wing.R)");
  const std::vector<Eigen::Matrix4d> R = rest_global_transforms(s);
  const std::vector<double> times = frame_times(o.period * std::max(o.cycles, 1), o.fps);
  std::vector<std::vector<Trs>> poses;
  for (double t : times) {
    std::vector<Trs> local = rest_pose(s);
    for (const auto& w : wings) {
      const double side = w.side != 0 ? w.side : (R[w.joints[0]](0, 3) >= 0 ? 1.0 : -1.0);
      for (size_t k = 0; k < w.joints.size(); ++k) {
        const double amp = (k == 0 ? o.amplitude_deg : o.outer_deg) * M_PI / 180.0;
        const double ph = 2 * M_PI * (t / o.period - o.lag * static_cast<double>(k));
        const auto G = global_transforms(s, local);
        rotate_in_model_space(s, G, w.joints[k],
                              Eigen::Quaterniond(Eigen::AngleAxisd(side * amp * std::sin(ph), Eigen::Vector3d::UnitZ())), local);
      }
    }
    poses.push_back(std::move(local));
  }
  return clip_from_poses(s, o.name, times, poses);
}

}  // namespace chimera
