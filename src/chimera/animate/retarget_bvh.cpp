// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/animate/retarget_bvh.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>

#include "chimera/animate/limb_chains.hpp"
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
    if (bvh_hips >= 0 && !torso.empty()) {
      target_hips = torso.front();
      map_bt[bvh_hips] = target_hips;
    }
    spread(bvh_spine, torso.size() > 1 ? std::vector<int>(torso.begin() + 1, torso.end()) : std::vector<int>{});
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
  auto left_axis = [&](const Skeleton& s, const std::vector<Eigen::Matrix4d>& R, bool is_bvh) -> Eigen::Vector3d {
    for (const char* role : {"upper", "clavicle"})
      for (const char* fam : {"leg", "arm"}) {
        int l = -1, r = -1;
        if (is_bvh) {
          for (int b = 0; b < s.size(); ++b) {
            const auto [lab, rl] = bvh_joint_role(s.joints[b].name, has_collar);
            if (rl != role) continue;
            if (lab == std::string(fam) + ".L" && l < 0) l = b;
            if (lab == std::string(fam) + ".R" && r < 0) r = b;
          }
        } else {
          auto il = target_role.find({std::string(fam) + ".L", role}), ir = target_role.find({std::string(fam) + ".R", role});
          if (il != target_role.end()) l = il->second;
          if (ir != target_role.end()) r = ir->second;
        }
        if (l >= 0 && r >= 0) {
          Eigen::Vector3d d = pos(R[l]) - pos(R[r]);
          d.y() = 0;
          if (d.norm() > 1e-9) return d.normalized();
        }
      }
    return Eigen::Vector3d::UnitX();
  };
  const Eigen::Vector3d lb = left_axis(B, RB, true), lt = left_axis(T, RT, false);
  auto frame = [](const Eigen::Vector3d& left) {
    Eigen::Matrix3d F;
    F.col(0) = left;
    F.col(1) = Eigen::Vector3d::UnitY();
    F.col(2) = F.col(0).cross(F.col(1));  // +X left, +Y up: +Z forward
    return F;
  };
  const Eigen::Quaterniond C(Eigen::Matrix3d(frame(lt) * frame(lb).transpose()));

  // Rest-offset rotation per mapped target joint: BVH rest bone direction (in target space) onto
  // the target's, each bone pointing at its nearest mapped descendant (same label first, then
  // midline, then any).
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
    if (map_tb[t] < 0 || t == target_hips) continue;
    const int d = mapped_descendant(t);
    if (d < 0) continue;
    const Eigen::Vector3d dt = pos(RT[d]) - pos(RT[t]);
    const Eigen::Vector3d db = C * (pos(RB[map_tb[d]]) - pos(RB[map_tb[t]]));
    if (dt.norm() < 1e-9 || db.norm() < 1e-9) continue;
    Qinv[t] = Eigen::Quaterniond::FromTwoVectors(db, dt).conjugate();
  }

  // Root path scale: leg lengths (upper to foot) of both.
  auto leg_length = [&](bool is_bvh) {
    double sum = 0;
    for (const char* side : {".L", ".R"}) {
      int u = -1, f = -1;
      if (is_bvh) {
        for (int b = 0; b < B.size(); ++b) {
          const auto [lab, rl] = bvh_joint_role(B.joints[b].name, has_collar);
          if (lab != std::string("leg") + side) continue;
          if (rl == "upper" && u < 0) u = b;
          if (rl == "foot" && f < 0) f = b;
        }
        if (u >= 0 && f >= 0) sum += (pos(RB[f]) - pos(RB[u])).norm();
      } else {
        auto iu = target_role.find({std::string("leg") + side, "upper"}), ifo = target_role.find({std::string("leg") + side, "foot"});
        if (iu != target_role.end() && ifo != target_role.end()) sum += (pos(RT[ifo->second]) - pos(RT[iu->second])).norm();
      }
    }
    return sum;
  };
  const double lb_len = leg_length(true), lt_len = leg_length(false);
  out.scale = lb_len > 0 && lt_len > 0 ? lt_len / lb_len : 1.0;

  const double D = clip.duration();
  const std::vector<double> times = frame_times(D, o.fps);
  std::vector<Eigen::Matrix4d> GB0 = global_transforms(B, sample_clip(B, clip, 0.0));
  Eigen::Quaterniond Y0 = Eigen::Quaterniond::Identity();
  if (o.face_forward && !out.upper_body && bvh_hips >= 0) {
    // Heading: the hips' left axis at frame 0 against its rest left axis, about +Y.
    Eigen::Vector3d l0 = C * (rotation_of(GB0[bvh_hips]) * rotation_of(RB[bvh_hips]).conjugate() * (C.conjugate() * lt));
    l0.y() = 0;
    if (l0.norm() > 1e-9) Y0 = Eigen::Quaterniond::FromTwoVectors(l0.normalized(), lt);
  }
  const Eigen::Quaterniond M = Y0 * C;
  const Eigen::Vector3d p0 = bvh_hips >= 0 ? pos(GB0[bvh_hips]) : Eigen::Vector3d::Zero();

  std::vector<std::vector<Trs>> poses;
  poses.reserve(times.size());
  std::vector<Eigen::Quaterniond> RB0(B.size());
  for (int b = 0; b < B.size(); ++b) RB0[b] = rotation_of(RB[b]);
  for (double t : times) {
    const std::vector<Eigen::Matrix4d> GB = global_transforms(B, sample_clip(B, clip, t));
    std::vector<Trs> local = rest_pose(T);
    std::vector<Eigen::Matrix4d> G(T.size());
    for (int j = 0; j < T.size(); ++j) {
      const int p = T.joints[j].parent;
      const Eigen::Matrix4d Gp = p >= 0 ? G[p] : Eigen::Matrix4d::Identity();
      const int b = map_tb[j];
      if (b >= 0) {
        // Eq. of the header: R_t(f) = M G_b(f) G_b(0)^-1 C^-1 Q^-1 R_t(rest).
        const Eigen::Quaterniond Rt =
            M * rotation_of(GB[b]) * RB0[b].conjugate() * C.conjugate() * Qinv[j] * rotation_of(RT[j]);
        local[j].r = (rotation_of(Gp).conjugate() * Rt).normalized();
        if (j == target_hips) {
          const Eigen::Vector3d P = pos(RT[j]) + out.scale * (M * (pos(GB[b]) - p0));
          local[j].t = (Gp.inverse() * P.homogeneous()).head<3>();
        }
      }
      G[j] = Gp * local[j].matrix();
    }
    poses.push_back(std::move(local));
  }
  out.clip = clip_from_poses(T, o.name.empty() ? clip.name : o.name, times, poses);
  return out;
}

}  // namespace chimera
