// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/animate/retarget_bvh.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>

#include "chimera/animate/limb_chains.hpp"
#include "chimera/animate/plant_feet.hpp"
#include "chimera/animate/pose_clip.hpp"

namespace chimera {

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

Eigen::Vector3d pos(const Eigen::Matrix4d& G) { return G.block<3, 1>(0, 3); }

// Roles along a limb, proximal first.
const std::vector<std::string> kLegRoles{"upper", "lower", "foot", "toe"};
const std::vector<std::string> kArmRoles{"clavicle", "upper", "lower", "hand"};

// Roles of a target chain from its length (templates: thigh shin foot toe; shoulder upper_arm
// forearm hand hand_end). A four-joint arm starts at a clavicle when its first bone is short.
std::vector<std::string> chain_roles(const LimbChain& c, const std::vector<Eigen::Matrix4d>& R) {
  const size_t n = c.joints.size();
  std::vector<std::string> roles(n);
  if (c.family == "leg") {
    for (size_t k = 0; k < n && k < kLegRoles.size(); ++k) roles[k] = kLegRoles[k];
  } else if (c.family == "arm") {
    bool clavicle = n >= 5;
    if (n == 4) {
      double total = 0;
      for (size_t k = 1; k < n; ++k) total += (pos(R[c.joints[k]]) - pos(R[c.joints[k - 1]])).norm();
      clavicle = (pos(R[c.joints[1]]) - pos(R[c.joints[0]])).norm() < 0.25 * total;
    }
    for (size_t k = 0; k < n; ++k) {
      const size_t r = k + (clavicle ? 0 : 1);
      if (r < kArmRoles.size()) roles[k] = kArmRoles[r];
    }
  }
  return roles;
}

// One leg side in both skeletons (-1: absent).
struct SideLeg {
  int bvh_upper = -1, bvh_foot = -1;
  int upper = -1, lower = -1, foot = -1;
};

// What the root's height is a ratio of: the capture's floor (the lowest its feet get) and standing
// hip height over its feet at rest, and the target's feet height and hip height over them at rest.
struct RootHeight {
  bool valid = false;
  double floor = 0, bvh_hips = 0, target_feet = 0, target_hips = 0;
};

RootHeight root_height(const std::vector<SideLeg>& legs, const std::vector<Eigen::Matrix4d>& RB,
                       const std::vector<Eigen::Matrix4d>& RT, const std::vector<std::vector<Eigen::Matrix4d>>& GB,
                       int bvh_hips, int target_hips) {
  RootHeight h;
  if (legs.empty() || bvh_hips < 0 || target_hips < 0) return h;
  h.floor = 1e300;
  double bvh_feet = 0;
  for (const SideLeg& l : legs) {
    for (const auto& G : GB) h.floor = std::min(h.floor, G[l.bvh_foot](1, 3));
    bvh_feet += RB[l.bvh_foot](1, 3) / legs.size();
    h.target_feet += RT[l.foot](1, 3) / legs.size();
  }
  h.bvh_hips = RB[bvh_hips](1, 3) - bvh_feet;
  h.target_hips = RT[target_hips](1, 3) - h.target_feet;
  h.valid = h.bvh_hips > 0 && h.target_hips > 0;
  return h;
}

// Where the capture's root path goes on the target: joint, scale, the capture's first position.
struct RootPath {
  int joint = -1;
  double scale = 1.0;
  Eigen::Vector3d p0 = Eigen::Vector3d::Zero();
  RootHeight height;
};

// The target's pose at each capture frame GB: every mapped joint copies its BVH bone's model-space
// rotation change (the equation of the header), the path joint also the root path.
std::vector<std::vector<Trs>> copy_motion(const Skeleton& T, const std::vector<Eigen::Matrix4d>& RT, const Skeleton& B,
                                          const std::vector<Eigen::Matrix4d>& RB,
                                          const std::vector<std::vector<Eigen::Matrix4d>>& GB, const std::vector<int>& map_tb,
                                          const std::vector<Eigen::Quaterniond>& Qinv, const Eigen::Quaterniond& C,
                                          const Eigen::Quaterniond& M, const RootPath& root) {
  std::vector<std::vector<Trs>> poses;
  poses.reserve(GB.size());
  std::vector<Eigen::Quaterniond> RB0(B.size());
  for (int b = 0; b < B.size(); ++b) RB0[b] = rotation_of(RB[b]);
  const RootHeight& h = root.height;
  for (const auto& GBf : GB) {
    std::vector<Trs> local = rest_pose(T);
    std::vector<Eigen::Matrix4d> G(T.size());
    for (int j = 0; j < T.size(); ++j) {
      const int p = T.joints[j].parent;
      const Eigen::Matrix4d Gp = p >= 0 ? G[p] : Eigen::Matrix4d::Identity();
      const int b = map_tb[j];
      if (b >= 0) {
        // Eq. of the header: R_t(f) = M G_b(f) G_b(0)^-1 C^-1 Q^-1 R_t(rest).
        const Eigen::Quaterniond Rt =
            M * rotation_of(GBf[b]) * RB0[b].conjugate() * C.conjugate() * Qinv[j] * rotation_of(RT[j]);
        local[j].r = (rotation_of(Gp).conjugate() * Rt).normalized();
        if (j == root.joint) {
          // Along the ground scaled by the legs; the height above ground as a ratio of standing.
          Eigen::Vector3d P = pos(RT[j]) + root.scale * (M * (pos(GBf[b]) - root.p0));
          if (h.valid) P.y() = h.target_feet + h.target_hips * (pos(GBf[b]).y() - h.floor) / h.bvh_hips;
          local[j].t = (Gp.inverse() * P.homogeneous()).head<3>();
        }
      }
      G[j] = Gp * local[j].matrix();
    }
    poses.push_back(std::move(local));
  }
  return poses;
}

// Rest-offset rotation (its inverse) per mapped target joint: BVH rest bone direction (in target
// space) onto the target's, each bone pointing at its nearest mapped descendant (same label first,
// then midline, then any). The root path joint `skip` has none.
std::vector<Eigen::Quaterniond> rest_offsets(const Skeleton& T, const std::vector<Eigen::Matrix4d>& RT,
                                             const std::vector<Eigen::Matrix4d>& RB, const std::vector<int>& map_tb,
                                             const Eigen::Quaterniond& C, int skip) {
  std::vector<std::vector<int>> kids(T.size());
  for (int j = 0; j < T.size(); ++j)
    if (T.joints[j].parent >= 0) kids[T.joints[j].parent].push_back(j);
  auto mapped_descendant = [&](int t) {
    std::vector<int> best(3, -1);
    std::vector<int> stack(kids[t].rbegin(), kids[t].rend());
    while (!stack.empty()) {
      const int d = stack.back();
      stack.pop_back();
      if (map_tb[d] >= 0) {
        const int rank = T.joints[d].label == T.joints[t].label ? 0 : limb_side(T.joints[d].label) == 0 ? 1 : 2;
        if (best[rank] < 0) best[rank] = d;
        continue;
      }
      for (auto it = kids[d].rbegin(); it != kids[d].rend(); ++it) stack.push_back(*it);
    }
    for (int d : best)
      if (d >= 0) return d;
    return -1;
  };
  std::vector<Eigen::Quaterniond> Qinv(T.size(), Eigen::Quaterniond::Identity());
  for (int t = 0; t < T.size(); ++t) {
    if (map_tb[t] < 0 || t == skip) continue;
    const int d = mapped_descendant(t);
    if (d < 0) continue;
    const Eigen::Vector3d dt = pos(RT[d]) - pos(RT[t]);
    const Eigen::Vector3d db = C * (pos(RB[map_tb[d]]) - pos(RB[map_tb[t]]));
    if (dt.norm() < 1e-9 || db.norm() < 1e-9) continue;
    Qinv[t] = Eigen::Quaterniond::FromTwoVectors(db, dt).conjugate();
  }
  return Qinv;
}

// Legs of both, per side: the capture's (upper, foot), the target's (upper, lower, foot).
std::vector<SideLeg> side_legs(const Skeleton& B, bool has_collar,
                               const std::map<std::pair<std::string, std::string>, int>& target_role) {
  std::vector<SideLeg> legs;
  for (const char* side : {".L", ".R"}) {
    SideLeg l;
    for (int b = 0; b < B.size(); ++b) {
      const auto [lab, rl] = bvh_joint_role(B.joints[b].name, has_collar);
      if (lab != std::string("leg") + side) continue;
      if (rl == "upper" && l.bvh_upper < 0) l.bvh_upper = b;
      if (rl == "foot" && l.bvh_foot < 0) l.bvh_foot = b;
    }
    auto role = [&](const char* r) {
      auto it = target_role.find({std::string("leg") + side, r});
      return it == target_role.end() ? -1 : it->second;
    };
    l.upper = role("upper"), l.lower = role("lower"), l.foot = role("foot");
    if (l.bvh_upper >= 0 && l.bvh_foot >= 0 && l.upper >= 0 && l.foot >= 0) legs.push_back(l);
  }
  return legs;
}

// Plants the target's feet during the capture's stance phases (plant_feet); returns the slip.
FootSlip plant_legs(const Skeleton& T, const std::vector<Eigen::Matrix4d>& RT, const std::vector<Eigen::Matrix4d>& RB,
                    const std::vector<std::vector<Eigen::Matrix4d>>& GB, const std::vector<SideLeg>& legs,
                    const std::vector<double>& times, std::vector<std::vector<Trs>>& poses, const ContactOptions& contacts) {
  std::vector<PlantLeg> plant;
  for (const SideLeg& l : legs) {
    if (l.lower < 0) continue;
    std::vector<Eigen::Vector3d> path;
    for (const auto& GBf : GB) path.push_back(pos(GBf[l.bvh_foot]));
    PlantLeg pl;
    pl.hip = l.upper, pl.knee = l.lower, pl.foot = l.foot;
    pl.length = (pos(RT[l.foot]) - pos(RT[l.upper])).norm();
    pl.contact = foot_contacts(path, times, (pos(RB[l.bvh_foot]) - pos(RB[l.bvh_upper])).norm(), contacts);
    plant.push_back(std::move(pl));
  }
  return plant_feet(T, times, poses, plant);
}

// The horizontal left axis of a skeleton at rest, from its left and right thighs, else upper arms,
// clavicles (BVH joints by name: target_role null; target joints by role).
Eigen::Vector3d left_axis(const Skeleton& s, const std::vector<Eigen::Matrix4d>& R, bool has_collar,
                          const std::map<std::pair<std::string, std::string>, int>* target_role) {
  for (const char* role : {"upper", "clavicle"})
    for (const char* fam : {"leg", "arm"}) {
      int l = -1, r = -1;
      if (!target_role) {
        for (int b = 0; b < s.size(); ++b) {
          const auto [lab, rl] = bvh_joint_role(s.joints[b].name, has_collar);
          if (rl != role) continue;
          if (lab == std::string(fam) + ".L" && l < 0) l = b;
          if (lab == std::string(fam) + ".R" && r < 0) r = b;
        }
      } else {
        auto il = target_role->find({std::string(fam) + ".L", role}), ir = target_role->find({std::string(fam) + ".R", role});
        if (il != target_role->end()) l = il->second;
        if (ir != target_role->end()) r = ir->second;
      }
      if (l >= 0 && r >= 0) {
        Eigen::Vector3d d = pos(R[l]) - pos(R[r]);
        d.y() = 0;
        if (d.norm() > 1e-9) return d.normalized();
      }
    }
  return Eigen::Vector3d::UnitX();
}

// +X left, +Y up: +Z forward.
Eigen::Matrix3d left_up_frame(const Eigen::Vector3d& left) {
  Eigen::Matrix3d F;
  F.col(0) = left;
  F.col(1) = Eigen::Vector3d::UnitY();
  F.col(2) = F.col(0).cross(F.col(1));
  return F;
}

// The deepest joint that is a strict ancestor of every joint in `of` (-1: none, or `of` empty).
int common_ancestor(const Skeleton& s, const std::vector<int>& of) {
  if (of.empty()) return -1;
  auto is_ancestor = [&](int a, int j) {
    for (int p = s.joints[j].parent; p >= 0; p = s.joints[p].parent)
      if (p == a) return true;
    return false;
  };
  for (int a = s.joints[of.front()].parent; a >= 0; a = s.joints[a].parent)
    if (std::all_of(of.begin(), of.end(), [&](int j) { return is_ancestor(a, j); })) return a;
  return -1;
}

}  // namespace

std::pair<std::string, std::string> bvh_joint_role(const std::string& name, bool has_collar) {
  std::string n = lower(name);
  std::string side;
  for (const char* p : {"left", "l_", "l"})
    if (n.rfind(p, 0) == 0 && n.size() > std::string(p).size()) {
      const std::string rest = n.substr(std::string(p).size());
      // A lone "l" prefix only before a known part ("lhipjoint", "lhand").
      if (std::string(p) == "l" && rest.rfind("hip", 0) != 0 && rest.rfind("hand", 0) != 0 && rest.rfind("finger", 0) != 0 &&
          rest.rfind("thumb", 0) != 0)
        continue;
      side = ".L", n = rest;
      break;
    }
  if (side.empty())
    for (const char* p : {"right", "r_", "r"})
      if (n.rfind(p, 0) == 0 && n.size() > std::string(p).size()) {
        const std::string rest = n.substr(std::string(p).size());
        if (std::string(p) == "r" && rest.rfind("hip", 0) != 0 && rest.rfind("hand", 0) != 0 && rest.rfind("finger", 0) != 0 &&
            rest.rfind("thumb", 0) != 0)
          continue;
        side = ".R", n = rest;
        break;
      }
  if (side.empty()) {
    if (n == "hips" || n == "hip" || n == "pelvis" || n == "root") return {"torso", "hips"};
    if (n == "lowerback" || n == "spine" || n == "spine1" || n == "spine2" || n == "spine3" || n == "chest" ||
        n == "chest2" || n == "upperchest" || n == "abdomen" || n == "thorax")
      return {"torso", "spine"};
    if (n == "lowerneck" || n == "neck" || n == "neck1" || n == "upperneck") return {"neck", "neck"};
    if (n == "head") return {"head", "head"};
    return {"", ""};
  }
  if (n == "upleg" || n == "hip" || n == "thigh" || n == "femur") return {"leg" + side, "upper"};
  if (n == "leg" || n == "knee" || n == "shin" || n == "tibia") return {"leg" + side, "lower"};
  if (n == "foot" || n == "ankle") return {"leg" + side, "foot"};
  if (n == "toebase" || n == "toe" || n == "toes") return {"leg" + side, "toe"};
  if (n == "collar" || n == "clavicle" || (n == "shoulder" && !has_collar)) return {"arm" + side, "clavicle"};
  if (n == "arm" || n == "uparm" || n == "shoulder" || n == "humerus") return {"arm" + side, "upper"};
  if (n == "forearm" || n == "elbow" || n == "radius") return {"arm" + side, "lower"};
  if (n == "hand" || n == "wrist") return {"arm" + side, "hand"};
  return {"", ""};  // hip joints with zero offset, fingers, thumbs: not mapped
}

Result<RetargetResult> retarget_bvh(const RiggedModel& bvh, const RiggedModel& target, const RetargetOptions& o) {
  if (bvh.clips.empty()) return bad_input("", "retarget: the BVH has no motion");
  if (!target.rigged()) return bad_input("", "retarget: the target has no skeleton");
  const Skeleton& B = bvh.skeleton;
  const Skeleton& T = target.skeleton;
  const Clip& clip = bvh.clips.front();
  const std::vector<Eigen::Matrix4d> RB = rest_global_transforms(B), RT = rest_global_transforms(T);

  // Target chains and their roles.
  const auto chains = limb_chains(T, {"torso", "neck", "head", "arm", "leg"});
  bool has_biped_legs = false;
  for (const auto& c : chains) has_biped_legs = has_biped_legs || c.family == "leg";
  RetargetResult out;
  out.upper_body = o.scope == RetargetScope::UpperBody || (o.scope == RetargetScope::Auto && !has_biped_legs);
  // (label, role) -> target joint; torso/neck keep their chains to spread BVH joints over.
  std::map<std::pair<std::string, std::string>, int> target_role;
  std::map<std::string, std::vector<int>> midline;
  for (const auto& c : chains) {
    if (c.family == "torso" || c.family == "neck") {
      if (midline[c.family].empty()) midline[c.family] = c.joints;  // the first (outermost) chain
      continue;
    }
    if (c.family == "head") {
      target_role.emplace(std::make_pair(c.label, std::string("head")), c.joints.front());
      continue;
    }
    const auto roles = chain_roles(c, RT);
    for (size_t k = 0; k < c.joints.size(); ++k)
      if (!roles[k].empty()) target_role.emplace(std::make_pair(c.label, roles[k]), c.joints[k]);
  }

  // BVH joints by role.
  bool has_collar = false;
  for (const auto& j : B.joints) has_collar = has_collar || lower(j.name).find("collar") != std::string::npos;
  std::vector<int> map_bt(B.size(), -1);
  std::vector<int> bvh_spine, bvh_neck;
  int bvh_hips = -1;
  for (int b = 0; b < B.size(); ++b) {
    const auto [label, role] = bvh_joint_role(B.joints[b].name, has_collar);
    if (label.empty()) continue;
    if (label == "torso" && role == "hips") {
      if (bvh_hips < 0) bvh_hips = b;
      continue;
    }
    if (label == "torso") { bvh_spine.push_back(b); continue; }
    if (label == "neck") { bvh_neck.push_back(b); continue; }
    auto it = target_role.find({label, role});
    if (it != target_role.end()) map_bt[b] = it->second;
  }
  // Midline chains: target chain ends meet BVH chain ends, the joints between spread evenly.
  auto spread = [&](const std::vector<int>& bj, const std::vector<int>& tj) {
    if (bj.empty() || tj.empty()) return;
    const size_t m = tj.size(), k = bj.size();
    for (size_t i = 0; i < m; ++i) {
      const size_t b = m == 1 ? 0 : static_cast<size_t>(std::lround(static_cast<double>(i) * (k - 1) / (m - 1)));
      if (map_bt[bj[b]] < 0) map_bt[bj[b]] = tj[i];
    }
  };
  const std::vector<int> torso = midline["torso"];
  int target_hips = -1;
  if (!out.upper_body) {
    // The capture's root drives the root of the leg subtree (the pelvis), so that every joint,
    // legs included, follows it; the spine joints spread over the torso chain above it.
    std::vector<int> leg_starts;
    for (const auto& c : chains)
      if (c.family == "leg") leg_starts.push_back(c.joints.front());
    target_hips = common_ancestor(T, leg_starts);
    if (target_hips < 0 && !torso.empty()) target_hips = torso.front();
    if (bvh_hips >= 0 && target_hips >= 0) map_bt[bvh_hips] = target_hips;
    std::vector<int> spine;
    for (int j : torso)
      if (j != target_hips) spine.push_back(j);
    spread(bvh_spine, spine);
  }
  spread(bvh_neck, midline["neck"]);
  if (out.upper_body)
    for (int b = 0; b < B.size(); ++b)
      if (map_bt[b] >= 0 && limb_family(T.joints[map_bt[b]].label) == "leg") map_bt[b] = -1;
  // One BVH joint per target joint: the first keeps it.
  std::vector<int> map_tb(T.size(), -1);
  for (int b = 0; b < B.size(); ++b) {
    if (map_bt[b] < 0) continue;
    if (map_tb[map_bt[b]] >= 0) { map_bt[b] = -1; continue; }
    map_tb[map_bt[b]] = b;
    out.mapped.emplace_back(B.joints[b].name, T.joints[map_bt[b]].name);
  }
  if (out.mapped.empty())
    return bad_input("", "retarget: no BVH joint maps onto the target (BVH names like Hips, Spine, Neck, Head, "
                         "LeftUpLeg, LeftArm; target labels torso, neck, head, arm.L/R, leg.L/R)");

  // Frames: C takes the BVH's (left, up) to the target's, from hips or shoulders at rest.
  const Eigen::Vector3d lb = left_axis(B, RB, has_collar, nullptr), lt = left_axis(T, RT, has_collar, &target_role);
  const Eigen::Quaterniond C(Eigen::Matrix3d(left_up_frame(lt) * left_up_frame(lb).transpose()));

  const std::vector<Eigen::Quaterniond> Qinv = rest_offsets(T, RT, RB, map_tb, C, target_hips);

  const std::vector<SideLeg> legs = side_legs(B, has_collar, target_role);
  // Root path scale: leg lengths (upper to foot) of both.
  double lb_len = 0, lt_len = 0;
  for (const SideLeg& l : legs) {
    lb_len += (pos(RB[l.bvh_foot]) - pos(RB[l.bvh_upper])).norm();
    lt_len += (pos(RT[l.foot]) - pos(RT[l.upper])).norm();
  }
  out.scale = lb_len > 0 && lt_len > 0 ? lt_len / lb_len : 1.0;

  const double D = clip.duration();
  const std::vector<double> times = frame_times(D, o.fps);
  std::vector<std::vector<Eigen::Matrix4d>> GB;
  GB.reserve(times.size());
  for (double t : times) GB.push_back(global_transforms(B, sample_clip(B, clip, t)));
  const std::vector<Eigen::Matrix4d>& GB0 = GB.front();
  Eigen::Quaterniond Y0 = Eigen::Quaterniond::Identity();
  if (o.face_forward && !out.upper_body && bvh_hips >= 0) {
    // Heading: the hips' left axis at frame 0 against its rest left axis, about +Y.
    Eigen::Vector3d l0 = C * (rotation_of(GB0[bvh_hips]) * rotation_of(RB[bvh_hips]).conjugate() * (C.conjugate() * lt));
    l0.y() = 0;
    if (l0.norm() > 1e-9) Y0 = Eigen::Quaterniond::FromTwoVectors(l0.normalized(), lt);
  }
  const Eigen::Quaterniond M = Y0 * C;
  const Eigen::Vector3d p0 = bvh_hips >= 0 ? pos(GB0[bvh_hips]) : Eigen::Vector3d::Zero();
  // Height above ground as a ratio: the capture's hips over its floor (the lowest its feet get),
  // against its standing height (hips over feet at rest), gives the target's over its feet at rest.
  const RootHeight height = root_height(legs, RB, RT, GB, bvh_hips, target_hips);
  if (target_hips >= 0 && map_tb[target_hips] >= 0) out.root = T.joints[target_hips].name;

  RootPath path;
  path.joint = target_hips;
  path.scale = out.scale;
  path.p0 = p0;
  path.height = height;
  std::vector<std::vector<Trs>> poses = copy_motion(T, RT, B, RB, GB, map_tb, Qinv, C, M, path);
  // Stance feet stay where they land: contacts from the capture's feet, held by IK on the target.
  if (!out.upper_body && o.plant_feet) out.foot_slip = plant_legs(T, RT, RB, GB, legs, times, poses, o.contacts);
  out.clip = clip_from_poses(T, o.name.empty() ? clip.name : o.name, times, poses);
  return out;
}

}  // namespace chimera
