// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/animate/gait.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "chimera/animate/limb_chains.hpp"
#include "chimera/animate/pose_clip.hpp"
#include "chimera/animate/two_bone_ik.hpp"

namespace chimera {

namespace {

Eigen::Vector3d pos(const Eigen::Matrix4d& G) { return G.block<3, 1>(0, 3); }

double wrap01(double x) { return x - std::floor(x); }

}  // namespace

int GaitResult::stance_of(int leg, double t) const {
  const double u = t / period - legs[leg].phase;
  const double frac = wrap01(u);
  if (frac > duty) return -1;
  return static_cast<int>(std::floor(u)) + 1;  // plant 0 is the one before t = 0
}

Result<GaitResult> gait(const RiggedModel& m, const GaitOptions& o) {
  const Skeleton& s = m.skeleton;
  const auto chains = limb_chains(s, leg_families());
  std::vector<LimbChain> legs_found;
  for (const auto& c : chains)
    if (c.joints.size() >= 2) legs_found.push_back(c);
  if (legs_found.empty())
    return bad_input("", "gait: the skeleton has no legs (no chain of joints labelled leg, foreleg or hindleg)");

  const bool walk = o.kind == GaitKind::Walk;
  GaitResult out;
  out.duty = o.duty > 0 ? o.duty : walk ? 0.6 : 0.5;
  const double stride_legs = o.stride > 0 ? o.stride : walk ? 0.8 : 1.1;
  const double period_1m = o.period_1m > 0 ? o.period_1m : walk ? 1.1 : 0.7;

  const std::vector<Eigen::Matrix4d> R = rest_global_transforms(s);
  double mean_len = 0;
  for (const auto& c : legs_found) {
    GaitLeg g;
    g.chain = c.joints;
    g.hip = c.joints.front();
    g.foot = c.joints.back();
    g.side = c.side != 0 ? c.side : (pos(R[g.hip]).x() >= 0 ? 1 : -1);
    // Knee: the chain joint nearest half the chain's path length from the hip.
    std::vector<double> along{0.0};
    for (size_t k = 1; k < c.joints.size(); ++k)
      along.push_back(along.back() + (pos(R[c.joints[k]]) - pos(R[c.joints[k - 1]])).norm());
    g.knee = c.joints.size() >= 3 ? c.joints[1] : -1;
    double best = 1e300;
    for (size_t k = 1; k + 1 < c.joints.size(); ++k)
      if (std::abs(along[k] - along.back() / 2) < best) best = std::abs(along[k] - along.back() / 2), g.knee = c.joints[k];
    g.length = (pos(R[g.foot]) - pos(R[g.hip])).norm();
    mean_len += g.length;
    out.legs.push_back(g);
  }
  mean_len /= out.legs.size();
  if (!(mean_len > 0)) return bad_input("", "gait: the legs have zero length");

  // Pairs: rank each side's legs back to front by hip z.
  for (int side : {1, -1}) {
    std::vector<int> idx;
    for (int i = 0; i < static_cast<int>(out.legs.size()); ++i)
      if (out.legs[i].side == side) idx.push_back(i);
    std::sort(idx.begin(), idx.end(), [&](int a, int b) { return pos(R[out.legs[a].hip]).z() < pos(R[out.legs[b].hip]).z(); });
    const int n = static_cast<int>(idx.size());
    for (int r = 0; r < n; ++r) {
      const double base = walk ? 0.5 * r / std::max(n, 1) : 0.5 * (r % 2);
      out.legs[idx[r]].phase = wrap01(base + (side < 0 ? 0.5 : 0.0));
    }
  }

  const double metres = mean_len * (m.meta.metres_per_unit > 0 ? m.meta.metres_per_unit : 1.0);
  out.period = period_1m * std::sqrt(std::max(metres, 1e-3));
  const double stride = stride_legs * mean_len;
  out.speed = stride / out.period;
  const double half_stance = 0.5 * out.duty * stride;
  const double bob = o.bob * mean_len;
  // Crouch: lower the body until every leg reaches its stance ends at the bob's low point... and
  // its high point, which is the binding one.
  double crouch = 0;
  for (const auto& g : out.legs) {
    const Eigen::Vector3d H = pos(R[g.hip]), F = pos(R[g.foot]);
    const double a = (pos(R[g.knee >= 0 ? g.knee : g.foot]) - H).norm() +
                     (g.knee >= 0 ? (F - pos(R[g.knee])).norm() : 0.0);
    const double reach = o.reach * a;
    const double dz = std::abs(F.z() - H.z()) + half_stance, dx = F.x() - H.x();
    const double need = reach * reach - dz * dz - dx * dx;
    const double drop = H.y() - std::max(F.y(), o.ground_clearance * mean_len);
    const double allowed = need > 0 ? std::sqrt(need) : 0.0;
    crouch = std::max(crouch, drop + bob - allowed);
  }
  out.crouch = std::max(crouch, 0.0);

  const double duration = out.period * std::max(o.cycles, 1);
  const std::vector<double> times = frame_times(duration, o.fps);
  // Plant k of a leg: its stance starting at (k - 1 + phase) period; the body is at the middle of
  // that stance halfway through, so the foot lands half a stance ahead of its rest place.
  const int nplants = std::max(o.cycles, 1) + 2;
  out.plants.resize(out.legs.size());
  for (size_t i = 0; i < out.legs.size(); ++i) {
    const Eigen::Vector3d F = pos(R[out.legs[i].foot]);
    for (int k = 0; k < nplants; ++k) {
      const double mid = (k - 1 + out.legs[i].phase + 0.5 * out.duty) * out.period;
      out.plants[i].push_back(Eigen::Vector3d(F.x(), std::max(F.y(), o.ground_clearance * mean_len), F.z() + out.speed * mid));
    }
  }
  const std::vector<int> roots = s.roots();
  std::vector<std::vector<Trs>> poses;
  poses.reserve(times.size());
  for (double t : times) {
    std::vector<Trs> local = rest_pose(s);
    const double y = -out.crouch - bob * 0.5 * (1 + std::cos(4 * M_PI * t / out.period));
    for (int r : roots) local[r].t += Eigen::Vector3d(0, y, out.speed * t);
    for (size_t i = 0; i < out.legs.size(); ++i) {
      const GaitLeg& g = out.legs[i];
      const double u = t / out.period - g.phase;
      const double frac = wrap01(u);
      const int k = static_cast<int>(std::floor(u)) + 1;
      Eigen::Vector3d target;
      if (frac <= out.duty) {
        target = out.plants[i][std::clamp(k, 0, nplants - 1)];
      } else {
        // Swing from plant k to plant k + 1, eased, lifted by a sine arch.
        const double w = (frac - out.duty) / (1 - out.duty);
        const double e = w * w * (3 - 2 * w);
        const Eigen::Vector3d A = out.plants[i][std::clamp(k, 0, nplants - 1)];
        const Eigen::Vector3d B = out.plants[i][std::clamp(k + 1, 0, nplants - 1)];
        target = (1 - e) * A + e * B;
        target.y() += o.lift * mean_len * std::sin(M_PI * w);
      }
      std::vector<Eigen::Matrix4d> G = global_transforms(s, local);
      const Eigen::Vector3d H = pos(G[g.hip]);
      if (g.knee < 0) {
        const Eigen::Vector3d F = pos(G[g.foot]);
        rotate_in_model_space(s, G, g.hip, Eigen::Quaterniond::FromTwoVectors(F - H, target - H), local);
        continue;
      }
      // Knees bend the way they are bent at rest; a straight leg bends its knee forward.
      reach_two_bones(s, local, g.hip, g.knee, g.foot, target, Eigen::Vector3d::UnitZ());
    }
    poses.push_back(std::move(local));
  }
  out.clip = clip_from_poses(s, o.name.empty() ? (walk ? "walk" : "trot") : o.name, times, poses);
  return out;
}

}  // namespace chimera
