// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "chimera/animate/retarget_bvh.hpp"
#include "chimera/io/load.hpp"
#include "../cli/process.hpp"
#include "../shared/ingested.hpp"
#include "synthetic_rigs.hpp"

using namespace chimera;
namespace fs = std::filesystem;

namespace {

const fs::path kBvh = fs::path(CHIMERA_DATA_DIR) / "mocap_cmu_131" / "131_01.bvh";

// Largest angle (radians) any joint's local rotation turns between consecutive keys of the clip,
// per second.
double max_angular_velocity(const Clip& c, int* joint = nullptr, double* when = nullptr) {
  double w = 0;
  for (const auto& ch : c.channels)
    for (size_t k = 1; k < ch.rotation.values.size(); ++k) {
      const double dt = ch.rotation.times[k] - ch.rotation.times[k - 1];
      const double v = ch.rotation.values[k].angularDistance(ch.rotation.values[k - 1]) / dt;
      if (v > w) {
        w = v;
        if (joint) *joint = ch.joint;
        if (when) *when = ch.rotation.times[k];
      }
    }
  return w;
}

void check_walk(const RiggedModel& bvh, const RiggedModel& target, const RetargetResult& r, const std::string& who) {
  const Skeleton& s = target.skeleton;
  EXPECT_GE(r.mapped.size(), 12u) << who;
  EXPECT_FALSE(r.upper_body);
  EXPECT_EQ(validate_clip(r.clip, s.size()), "") << who;
  // Root: the joint both legs hang from (found here from the labels, not from what the retarget
  // says it drove), whose path the BVH's hips give.
  int root = -1;
  {
    int l = -1, rr = -1;
    for (int j = 0; j < s.size(); ++j) {
      const int p = s.joints[j].parent;
      const std::string pl = p >= 0 ? s.joints[p].label : "";
      if (s.joints[j].label == "leg.L" && pl != "leg.L" && l < 0) l = j;
      if (s.joints[j].label == "leg.R" && pl != "leg.R" && rr < 0) rr = j;
    }
    ASSERT_GE(l, 0);
    ASSERT_GE(rr, 0);
    for (int a = s.joints[l].parent; a >= 0 && root < 0; a = s.joints[a].parent)
      for (int b = s.joints[rr].parent; b >= 0; b = s.joints[b].parent)
        if (a == b) { root = a; break; }
  }
  ASSERT_GE(root, 0);
  EXPECT_EQ(r.root, s.joints[root].name) << who;
  double height = 0;
  for (const auto& G : rest_global_transforms(s)) height = std::max(height, G(1, 3));
  const double D = r.clip.duration();
  ASSERT_GT(D, 5.0);
  const auto G0 = global_transforms(s, sample_clip(s, r.clip, 0));
  const auto G1 = global_transforms(s, sample_clip(s, r.clip, D));
  const Eigen::Vector3d move = G1[root].block<3, 1>(0, 3) - G0[root].block<3, 1>(0, 3);
  // 131_01 walks about 3.5 m: forward (+Z after face_forward) by more than a body height.
  EXPECT_GT(move.z(), 1.0 * height) << who << " root moved " << move.transpose();
  EXPECT_LT(std::hypot(move.x(), 0.0), 0.5 * move.z()) << who;
  // No flips: a flipped bone turns by ~pi in one 1/30 s key, 90 rad/s; real motion stays far below.
  const double w = max_angular_velocity(r.clip);
  // No flips introduced: each mapped bone turns, frame to frame, exactly as far as its BVH bone
  // (the retarget is a constant change of frame on both sides), and where the capture itself is
  // smooth (< 20 rad/s) so is the result. 131_01 has a right-wrist glitch of ~135 rad/s at 1.97 s
  // in the data, which is copied, not made.
  double worst_excess = 0, smooth_max = 0;
  const std::vector<double> times = [&] {
    std::vector<double> t;
    for (const auto& ch : r.clip.channels)
      if (!ch.rotation.empty()) return ch.rotation.times;
    return t;
  }();
  ASSERT_GT(times.size(), 100u);
  std::vector<Eigen::Matrix4d> gt_prev, gb_prev;
  for (size_t k = 0; k < times.size(); ++k) {
    const auto GT = global_transforms(s, sample_clip(s, r.clip, times[k]));
    const auto GB = global_transforms(bvh.skeleton, sample_clip(bvh.skeleton, bvh.clips[0], times[k]));
    if (k > 0) {
      const double dt = times[k] - times[k - 1];
      for (const auto& [bn, tn] : r.mapped) {
        const int b = bvh.skeleton.find(bn), t = s.find(tn);
        auto rot = [](const Eigen::Matrix4d& G) { return Eigen::Quaterniond(Eigen::Matrix3d(G.block<3, 3>(0, 0).colwise().normalized())); };
        const double vt = rot(GT[t]).angularDistance(rot(gt_prev[t])) / dt;
        const double vb = rot(GB[b]).angularDistance(rot(gb_prev[b])) / dt;
        // Thighs and shins are turned further by the foot planting's IK during stance (see
        // RootMotion.*); every other bone, the feet included, keeps the capture's rotation.
        const auto [fam, role] = bvh_joint_role(bn, true);
        const bool planted = fam.rfind("leg", 0) == 0 && (role == "upper" || role == "lower");
        if (!planted) worst_excess = std::max(worst_excess, vt - vb);
        if (vb < 20.0) smooth_max = std::max(smooth_max, vt);
      }
    }
    gt_prev = GT;
    gb_prev = GB;
  }
  std::printf("[%s] bone turn rate beyond the BVH's: %.2e rad/s; max where the capture is smooth: %.2f rad/s\n",
              who.c_str(), worst_excess, smooth_max);
  EXPECT_LT(worst_excess, 0.01) << who;
  EXPECT_LT(smooth_max, 20.0) << who;
  std::printf("[%s] mapped %zu joints, root scale %.4f, root moved %.3f (height %.3f), max angular velocity %.2f rad/s\n",
              who.c_str(), r.mapped.size(), r.scale, move.norm(), height, w);
  // The feet keep near the ground: the lowest leg joint over the walk stays within a tenth of the
  // height of its rest height (a wrong rest offset would swing the legs out or through the floor).
  double lowest = 1e300, rest_lowest = 1e300;
  const auto R = rest_global_transforms(s);
  for (int j = 0; j < s.size(); ++j)
    if (s.joints[j].label.rfind("leg", 0) == 0) rest_lowest = std::min(rest_lowest, R[j](1, 3));
  for (int i = 0; i <= 50; ++i) {
    const auto G = global_transforms(s, sample_clip(s, r.clip, D * i / 50));
    for (int j = 0; j < s.size(); ++j)
      if (s.joints[j].label.rfind("leg", 0) == 0) lowest = std::min(lowest, G[j](1, 3));
  }
  EXPECT_NEAR(lowest, rest_lowest, 0.1 * height) << who;
}

TEST(RetargetBvh, Cmu131WalkOntoCesiumManAndIngestedMan) {
  auto bvh = io::load_model(kBvh);
  ASSERT_TRUE(bvh.ok()) << bvh.error().what();
  {
    int j = -1;
    double t = 0;
    const double w = max_angular_velocity(bvh->clips[0], &j, &t);
    std::printf("[131_01.bvh] itself: max angular velocity %.2f rad/s (%s at %.3f s)\n", w,
                j >= 0 ? bvh->skeleton.joints[j].name.c_str() : "-", t);
  }
  for (const char* file : {"cesium_man/CesiumMan.glb", "man/man.off"}) {
    const Result<RiggedModel>& target = test::ingested(file);
    ASSERT_TRUE(target.ok()) << file << ": " << target.error().what();
    auto r = retarget_bvh(*bvh, target.value());
    ASSERT_TRUE(r.ok()) << file << ": " << r.error().what();
    check_walk(*bvh, target.value(), *r, file);
  }
}

TEST(RetargetBvh, CentaurGetsTheUpperBodyOnly) {
  auto bvh = io::load_model(kBvh);
  ASSERT_TRUE(bvh.ok());
  test::CreatureSpec spec;
  spec.upper_body = true;
  const RiggedModel centaur = test::creature(spec);
  auto r = retarget_bvh(*bvh, centaur);
  ASSERT_TRUE(r.ok()) << r.error().what();
  EXPECT_TRUE(r->upper_body);
  bool arm = false;
  for (const auto& ch : r->clip.channels) {
    const std::string& label = centaur.skeleton.joints[ch.joint].label;
    EXPECT_EQ(label.find("leg"), std::string::npos) << "horse leg " << centaur.skeleton.joints[ch.joint].name << " moved";
    EXPECT_NE(label, "torso") << "horse body moved";
    EXPECT_TRUE(ch.translation.empty());
    arm = arm || label.rfind("arm", 0) == 0;
  }
  EXPECT_TRUE(arm);
  // Left arm only: the capture's right wrist glitches (see check_walk).
  for (const auto& ch : r->clip.channels)
    if (centaur.skeleton.joints[ch.joint].label == "arm.L") {
      Clip one;
      one.channels = {ch};
      EXPECT_LT(max_angular_velocity(one), 20.0) << centaur.skeleton.joints[ch.joint].name;
    }
}

TEST(RetargetBvh, RestPoseDifferenceIsAbsorbed) {
  // A BVH in T-pose onto a target with arms down: at a frame where the capture holds the T-pose
  // the target's upper arm must point sideways too (the rest-offset rotation at work).
  const chimera::test::ScratchDir scratch;  // this test's own folder (mkdtemp), removed after
  const fs::path dir = scratch.path();
  const fs::path f = dir / "tpose.bvh";
  std::ofstream(f) << "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
                      " JOINT LeftArm\n {\n  OFFSET 1 1 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n"
                      "  JOINT LeftForeArm\n  {\n   OFFSET 1 0 0\n   CHANNELS 3 Zrotation Xrotation Yrotation\n"
                      "   End Site\n   {\n    OFFSET 1 0 0\n   }\n  }\n }\n}\nMOTION\nFrames: 2\nFrame Time: 0.5\n"
                      "0 0 0 0 0 0 0 0 0 0 0 0\n0 0 0 0 0 0 -90 0 0 0 0 0\n";
  auto bvh = io::load_model(f);
  ASSERT_TRUE(bvh.ok()) << bvh.error().what();
  test::CreatureSpec spec;
  spec.upper_body = true;
  const RiggedModel centaur = test::creature(spec);
  RetargetOptions o;
  o.fps = 2;
  auto r = retarget_bvh(*bvh, centaur, o);
  ASSERT_TRUE(r.ok()) << r.error().what();
  const Skeleton& s = centaur.skeleton;
  const int up = s.find("upper_arm.L"), fo = s.find("forearm.L");
  auto dir_at = [&](double t) {
    const auto G = global_transforms(s, sample_clip(s, r->clip, t));
    return Eigen::Vector3d(G[fo].block<3, 1>(0, 3) - G[up].block<3, 1>(0, 3)).normalized();
  };
  // Frame 0: T-pose, the arm along +X (the performer's left is +X here as in CMU data).
  EXPECT_GT(dir_at(0).dot(Eigen::Vector3d::UnitX()), 0.99) << dir_at(0).transpose();
  // Frame 1: the upper arm turned -90 degrees about Z: pointing down.
  EXPECT_GT(dir_at(1).dot(-Eigen::Vector3d::UnitY()), 0.99) << dir_at(1).transpose();
}

TEST(RetargetBvh, RotationOrderComesFromTheChannels) {
  EXPECT_EQ(bvh_joint_role("LeftUpLeg", false), std::make_pair(std::string("leg.L"), std::string("upper")));
  EXPECT_EQ(bvh_joint_role("RightShoulder", false), std::make_pair(std::string("arm.R"), std::string("clavicle")));
  EXPECT_EQ(bvh_joint_role("RightShoulder", true), std::make_pair(std::string("arm.R"), std::string("upper")));
  EXPECT_EQ(bvh_joint_role("lowerback", true), std::make_pair(std::string("torso"), std::string("spine")));
  EXPECT_EQ(bvh_joint_role("LHipJoint", true).first, "");
  EXPECT_EQ(bvh_joint_role("Head", true), std::make_pair(std::string("head"), std::string("head")));
}

TEST(RetargetBvh, NoJointThatMapsIsBadInput) {
  const chimera::test::ScratchDir scratch;  // this test's own folder (mkdtemp), removed after
  const fs::path dir = scratch.path();
  const fs::path f = dir / "alien.bvh";
  std::ofstream(f) << "HIERARCHY\nROOT Blob\n{\n OFFSET 0 0 0\n CHANNELS 3 Xrotation Yrotation Zrotation\n"
                      " End Site\n {\n  OFFSET 0 1 0\n }\n}\nMOTION\nFrames: 2\nFrame Time: 0.1\n0 0 0\n10 0 0\n";
  auto bvh = io::load_model(f);
  ASSERT_TRUE(bvh.ok()) << bvh.error().what();
  auto r = retarget_bvh(*bvh, test::creature());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, ErrorKind::BadInput);
  EXPECT_NE(r.error().message.find("no BVH joint maps"), std::string::npos);
}

}  // namespace
