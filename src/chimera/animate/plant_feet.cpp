// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/animate/plant_feet.hpp"

#include <algorithm>
#include <cmath>

#include "chimera/animate/pose_clip.hpp"
#include "chimera/animate/two_bone_ik.hpp"

namespace chimera {

namespace {

Eigen::Vector3d pos(const Eigen::Matrix4d& G) { return G.block<3, 1>(0, 3); }

// Runs of true as [begin, end] (inclusive) key ranges.
std::vector<std::pair<int, int>> runs(const std::vector<bool>& c) {
  std::vector<std::pair<int, int>> out;
  const int n = static_cast<int>(c.size());
  for (int k = 0; k < n;) {
    if (!c[k]) { ++k; continue; }
    int e = k;
    while (e + 1 < n && c[e + 1]) ++e;
    out.emplace_back(k, e);
    k = e + 1;
  }
  return out;
}

}  // namespace

std::vector<bool> foot_contacts(const std::vector<Eigen::Vector3d>& path, const std::vector<double>& times, double leg_length,
                                const ContactOptions& o) {
  const int n = static_cast<int>(path.size());
  std::vector<bool> c(n, false);
  if (n < 2 || !(leg_length > 0)) return c;
  double ground = 1e300;
  for (const auto& p : path) ground = std::min(ground, p.y());
  for (int k = 0; k < n; ++k) {
    const int a = std::max(k - 1, 0), b = std::min(k + 1, n - 1);
    Eigen::Vector3d d = path[b] - path[a];
    d.y() = 0;
    const double speed = d.norm() / std::max(times[b] - times[a], 1e-12);
    c[k] = path[k].y() - ground < o.height * leg_length && speed < o.speed * leg_length;
  }
  for (const auto& [b, e] : runs(c))
    if (times[e] - times[b] < o.min_duration)
      for (int k = b; k <= e; ++k) c[k] = false;
  return c;
}

FootSlip measure_slip(const Skeleton& s, const std::vector<std::vector<Trs>>& poses, const std::vector<PlantLeg>& legs) {
  FootSlip out;
  std::vector<std::vector<Eigen::Vector3d>> feet(legs.size());
  for (const auto& p : poses) {
    const auto G = global_transforms(s, p);
    for (size_t l = 0; l < legs.size(); ++l) feet[l].push_back(pos(G[legs[l].foot]));
  }
  for (size_t l = 0; l < legs.size(); ++l)
    for (const auto& [b, e] : runs(legs[l].contact)) {
      ++out.stances;
      for (int k = b; k <= e && k < static_cast<int>(feet[l].size()); ++k) {
        const double d = (feet[l][k] - feet[l][b]).norm();
        out.after = std::max(out.after, d);
        if (legs[l].length > 0) out.after_legs = std::max(out.after_legs, d / legs[l].length);
      }
    }
  out.before = out.after, out.before_legs = out.after_legs;
  return out;
}

FootSlip plant_feet(const Skeleton& s, const std::vector<double>& times, std::vector<std::vector<Trs>>& poses,
                    const std::vector<PlantLeg>& legs, const PlantOptions& o) {
  const FootSlip before = measure_slip(s, poses, legs);
  const int n = static_cast<int>(poses.size());
  for (const PlantLeg& leg : legs) {
    if (leg.hip < 0 || leg.knee < 0 || leg.foot < 0 || static_cast<int>(leg.contact.size()) != n) continue;
    // The foot's model-space path and rotation as retargeted.
    std::vector<Eigen::Vector3d> F(n);
    std::vector<Eigen::Quaterniond> Rf(n);
    for (int k = 0; k < n; ++k) {
      const auto G = global_transforms(s, poses[k]);
      F[k] = pos(G[leg.foot]);
      Rf[k] = rotation_of(G[leg.foot]);
    }
    const auto stances = runs(leg.contact);
    std::vector<Eigen::Vector3d> plant;
    for (const auto& [b, e] : stances) {
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (int k = b; k <= e; ++k) mean += F[k];
      plant.push_back(mean / (e - b + 1));
    }
    for (int k = 0; k < n; ++k) {
      // The stance this key is in, or the nearest within the blend time, and how much it pulls.
      double w = 0;
      int which = -1;
      for (size_t r = 0; r < stances.size(); ++r) {
        const auto [b, e] = stances[r];
        const double dt = k < b ? times[b] - times[k] : k > e ? times[k] - times[e] : 0.0;
        if (dt >= o.blend && dt > 0) continue;
        const double u = 1.0 - dt / o.blend, wr = dt == 0 ? 1.0 : u * u * (3 - 2 * u);
        if (wr > w) w = wr, which = static_cast<int>(r);
      }
      if (which < 0) continue;
      const Eigen::Vector3d target = (1 - w) * F[k] + w * plant[which];
      const int up = s.joints[leg.hip].parent;
      const Eigen::Quaterniond frame =
          up >= 0 ? rotation_of(global_transforms(s, poses[k])[up]) : Eigen::Quaterniond::Identity();
      reach_two_bones(s, poses[k], leg.hip, leg.knee, leg.foot, target, frame * Eigen::Vector3d::UnitZ());
      // The foot keeps the rotation the capture gave it.
      const int fp = s.joints[leg.foot].parent;
      const auto G = global_transforms(s, poses[k]);
      poses[k][leg.foot].r = (rotation_of(G[fp]).conjugate() * Rf[k]).normalized();
    }
  }
  FootSlip out = measure_slip(s, poses, legs);
  out.before = before.after, out.before_legs = before.after_legs;
  return out;
}

}  // namespace chimera
