// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Labelled skeletons for the animate tests: a body along +Z with any number of leg pairs, an
// optional humanoid upper body (a centaur's), a tail and wings; and a skinned mesh of capsules
// around them when a test needs vertices.
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "../shared/capsule_characters.hpp"
#include "chimera/core/model.hpp"

namespace chimera::test {

struct CreatureSpec {
  int leg_pairs = 2;
  bool upper_body = false;  // humanoid torso, neck, head and arms on the front (a centaur)
  bool tail = true;
  bool wings = false;
  double hip_height = 1.0;
  double body_length = 1.6;
};

inline int add_joint(Skeleton& s, const std::string& name, int parent, const std::string& label, const Eigen::Vector3d& p) {
  Joint j;
  j.name = name;
  j.parent = parent;
  j.label = label;
  j.rest.t = p;  // model-space positions first; made local below
  s.joints.push_back(j);
  return s.size() - 1;
}

// Joint rest translations given in model space become local (no rotations: frames stay aligned).
inline void localize(Skeleton& s) {
  std::vector<Eigen::Vector3d> world(s.size());
  for (int j = 0; j < s.size(); ++j) world[j] = s.joints[j].rest.t;
  for (int j = 0; j < s.size(); ++j)
    if (s.joints[j].parent >= 0) s.joints[j].rest.t = world[j] - world[s.joints[j].parent];
  rebind_to_rest(s);
}

// Leg labels: one pair "leg", two pairs foreleg + hindleg, more pairs "leg" again (an insect).
inline RiggedModel creature(const CreatureSpec& c = {}) {
  using V = Eigen::Vector3d;
  RiggedModel m;
  m.meta.name = "creature" + std::to_string(2 * c.leg_pairs);
  Skeleton& s = m.skeleton;
  const double h = c.hip_height, L = c.body_length;
  const int hips = add_joint(s, "hips", -1, "torso", V(0, h, -L / 2));
  const int chest = add_joint(s, "chest", hips, "torso", V(0, h, L / 2));
  add_joint(s, "neck", chest, "neck", V(0, h + 0.2, L / 2 + 0.1));
  add_joint(s, "head", 2, "head", V(0, h + 0.4, L / 2 + 0.2));
  for (int i = 0; i < c.leg_pairs; ++i) {
    // Pair 0 at the back.
    const double z = c.leg_pairs == 1 ? 0.0 : -L / 2 + L * i / (c.leg_pairs - 1);
    std::string fam = "leg";
    if (c.leg_pairs == 2) fam = i == 0 ? "hindleg" : "foreleg";
    const int parent = i == c.leg_pairs - 1 && c.leg_pairs > 1 ? chest : hips;
    for (int side : {1, -1}) {
      const std::string sfx = side > 0 ? ".L" : ".R";
      const std::string n = fam + std::to_string(i) + sfx;
      const double x = 0.25 * side;
      const int a = add_joint(s, n + "_hip", parent, fam + sfx, V(x, h, z));
      const int b = add_joint(s, n + "_knee", a, fam + sfx, V(x, 0.5 * h, z + 0.04));
      const int f = add_joint(s, n + "_ankle", b, fam + sfx, V(x, 0.08 * h, z));
      add_joint(s, n + "_toe", f, fam + sfx, V(x, 0.0, z + 0.12));
    }
  }
  if (c.upper_body) {
    const int spine = add_joint(s, "human_spine", chest, "torso", V(0, h + 0.5, L / 2));
    for (int side : {1, -1}) {
      const std::string sfx = side > 0 ? ".L" : ".R";
      const int cl = add_joint(s, "clavicle" + sfx, spine, "arm" + sfx, V(0.1 * side, h + 0.8, L / 2));
      const int up = add_joint(s, "upper_arm" + sfx, cl, "arm" + sfx, V(0.2 * side, h + 0.8, L / 2));
      const int fo = add_joint(s, "forearm" + sfx, up, "arm" + sfx, V(0.35 * side, h + 0.6, L / 2));
      add_joint(s, "hand" + sfx, fo, "arm" + sfx, V(0.45 * side, h + 0.45, L / 2));
    }
  }
  if (c.tail) {
    int p = hips;
    for (int k = 0; k < 3; ++k) p = add_joint(s, "tail" + std::to_string(k), p, "tail", V(0, h + 0.05, -L / 2 - 0.1 - 0.2 * k));
  }
  if (c.wings)
    for (int side : {1, -1}) {
      const std::string sfx = side > 0 ? ".L" : ".R";
      int p = chest;
      for (int k = 0; k < 3; ++k) p = add_joint(s, "wing" + std::to_string(k) + sfx, p, "wing" + sfx, V(side * (0.2 + 0.4 * k), h + 0.1, L / 4));
    }
  localize(s);
  return m;
}

// Highest rest joint: the body height the gait tolerance is measured against.
inline double body_height(const Skeleton& s) {
  double top = 0;
  for (const auto& G : rest_global_transforms(s)) top = std::max(top, G(1, 3));
  return top;
}

// Capsules around every bone, skinned rigidly to the bone's start joint (enough for the CLI and
// export tests, which check that vertices move, not how well).
inline void add_capsule_skin(RiggedModel& m, double radius = 0.06, double h = 0.05) {
  const auto G = rest_global_transforms(m.skeleton);
  std::vector<test_shapes::Capsule> caps;
  std::vector<int> owner;
  for (int j = 0; j < m.skeleton.size(); ++j) {
    const int p = m.skeleton.joints[j].parent;
    if (p < 0) continue;
    caps.push_back({G[p].block<3, 1>(0, 3), G[j].block<3, 1>(0, 3), radius, ""});
    owner.push_back(p);
  }
  m.mesh = test_shapes::mesh_capsules(caps, h);
  std::vector<Eigen::Triplet<double>> trip;
  for (int v = 0; v < m.mesh.num_vertices(); ++v) {
    int best = 0;
    double d = 1e300;
    for (size_t c = 0; c < caps.size(); ++c) {
      const double e = test_shapes::capsule_distance(caps[c], m.mesh.V.row(v).transpose());
      if (e < d) d = e, best = static_cast<int>(c);
    }
    trip.emplace_back(v, owner[best], 1.0);
  }
  m.weights = SkinWeights(m.mesh.num_vertices(), m.skeleton.size());
  m.weights.setFromTriplets(trip.begin(), trip.end());
  m.weights.makeCompressed();
}

}  // namespace chimera::test
