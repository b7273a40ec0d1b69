// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "chimera/core/skeleton.hpp"
#include "chimera/io/formats.hpp"
#include "chimera/io/load.hpp"

using namespace chimera;
namespace fs = std::filesystem;

namespace {

fs::path write_temp(const std::string& name, const std::string& text) {
  const fs::path dir = fs::path(testing::TempDir()) / "chimera_bvh";
  fs::create_directories(dir);
  const fs::path p = dir / name;
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

// One root with the given channels and one child with an End Site, then the frame lines.
std::string one_joint_bvh(const std::string& channels, const std::string& frames, int num_frames = 1) {
  return "HIERARCHY\nROOT Base\n{\n  OFFSET 1 2 3\n  CHANNELS " + channels +
         "\n  JOINT Arm\n  {\n    OFFSET 0 1 0\n    End Site\n    {\n      OFFSET 0 2 0\n    }\n  }\n}\n"
         "MOTION\nFrames: " + std::to_string(num_frames) + "\nFrame Time: 0.5\n" + frames;
}

std::string error_of(const std::string& name, const std::string& text) {
  auto r = io::read_bvh(write_temp(name, text));
  EXPECT_FALSE(r.ok()) << name << " was accepted";
  if (r.ok()) return "";
  EXPECT_EQ(r.error().kind, ErrorKind::BadInput);
  EXPECT_EQ(r.error().what().find('\n'), std::string::npos);
  return r.error().message;
}

Eigen::Vector3d transformed(const Eigen::Quaterniond& q, double x, double y, double z) {
  return q * Eigen::Vector3d(x, y, z);
}

}  // namespace

TEST(Bvh, CmuWalkHierarchyAndMotion) {
  const fs::path p = fs::path(CHIMERA_DATA_DIR) / "mocap_cmu_131/131_01.bvh";
  auto r = io::read_bvh(p);
  ASSERT_TRUE(r.ok()) << r.error().what();
  const RiggedModel& m = *r;
  // 31 joints plus 7 End Sites (toes, head, fingers and thumbs), named "<parent>_End".
  EXPECT_EQ(m.skeleton.size(), 38);
  int ends = 0;
  for (const auto& j : m.skeleton.joints) ends += j.name.size() > 4 && j.name.substr(j.name.size() - 4) == "_End";
  EXPECT_EQ(ends, 7);
  EXPECT_GE(m.skeleton.find("Head_End"), 0);
  EXPECT_EQ(m.skeleton.joints[m.skeleton.find("Head_End")].parent, m.skeleton.find("Head"));
  EXPECT_EQ(validate_skeleton(m.skeleton), "");
  EXPECT_EQ(m.mesh.num_vertices(), 0);
  ASSERT_EQ(m.clips.size(), 1u);
  const Clip& c = m.clips[0];
  EXPECT_EQ(c.name, "131_01");
  EXPECT_EQ(validate_clip(c, m.skeleton.size()), "");
  EXPECT_EQ(c.channels.size(), 31u);  // every real joint rotates; End Sites have no channels
  for (const auto& ch : c.channels) EXPECT_EQ(ch.rotation.times.size(), 994u);
  EXPECT_NEAR(c.duration(), 993.0 / 120.0, 1e-3);

  // Rest pose: offsets, identity rotations; inverse binds undo it.
  const int knee = m.skeleton.find("LeftKnee");
  EXPECT_TRUE(m.skeleton.joints[knee].rest.t.isApprox(Eigen::Vector3d(2.49329, -6.85026, 0.0)));
  EXPECT_TRUE(m.skeleton.joints[knee].rest.r.isApprox(Eigen::Quaterniond::Identity()));
  const auto g = rest_global_transforms(m.skeleton);
  for (int j = 0; j < m.skeleton.size(); ++j)
    EXPECT_TRUE((g[j] * m.skeleton.joints[j].inverse_bind).isIdentity(1e-9));

  // The root's position channels become absolute translations; the walk goes forward along +Z.
  const JointAnimation* root = nullptr;
  for (const auto& ch : c.channels)
    if (ch.joint == 0) root = &ch;
  ASSERT_NE(root, nullptr);
  ASSERT_EQ(root->translation.values.size(), 994u);
  EXPECT_TRUE(root->translation.values.front().isApprox(Eigen::Vector3d(5.23, 16.9002, -33.8986), 1e-6));
  const Eigen::Vector3d travel = root->translation.values.back() - root->translation.values.front();
  EXPECT_GT(travel.z(), 30.0);
  EXPECT_LT(std::abs(travel.y()), 5.0);
  // The head stays above the hips over the whole clip (rotations composed in a sane order).
  const int head = m.skeleton.find("Head");
  for (double t = 0; t < c.duration(); t += 0.5) {
    const auto gp = global_transforms(m.skeleton, sample_clip(m.skeleton, c, t));
    EXPECT_GT(gp[head](1, 3), gp[0](1, 3) + 5.0) << "t=" << t;
  }
}

TEST(Bvh, LoadModelAcceptsMotionOnly) {
  auto r = io::load_model(fs::path(CHIMERA_DATA_DIR) / "mocap_cmu_131/131_03.bvh");
  ASSERT_TRUE(r.ok()) << r.error().what();
  ASSERT_EQ(r->clips.size(), 1u);
  EXPECT_NEAR(r->clips[0].duration(), 1101 * 0.0083333, 1e-6);
  EXPECT_EQ(r->skeleton.size(), 38);
}

TEST(Bvh, RotationChannelsComposeInListedOrder) {
  // Zrotation Xrotation Yrotation = 90 90 0: R = Rz(90) Rx(90), which maps x->y, y->z, z->x.
  auto r = io::read_bvh(write_temp("zxy.bvh", one_joint_bvh("3 Zrotation Xrotation Yrotation", "90 90 0\n")));
  ASSERT_TRUE(r.ok()) << r.error().what();
  ASSERT_EQ(r->clips[0].channels.size(), 1u);
  const auto& ch = r->clips[0].channels[0];
  EXPECT_TRUE(ch.translation.empty());
  ASSERT_EQ(ch.rotation.values.size(), 1u);
  const Eigen::Quaterniond q = ch.rotation.values[0];
  EXPECT_TRUE(transformed(q, 1, 0, 0).isApprox(Eigen::Vector3d(0, 1, 0), 1e-12));
  EXPECT_TRUE(transformed(q, 0, 1, 0).isApprox(Eigen::Vector3d(0, 0, 1), 1e-12));
  EXPECT_TRUE(transformed(q, 0, 0, 1).isApprox(Eigen::Vector3d(1, 0, 0), 1e-12));
  // The quaternion itself: qz(90) * qx(90) = (w, x, y, z) = (1/2, 1/2, 1/2, 1/2).
  EXPECT_NEAR(std::abs(q.w()), 0.5, 1e-12);
  EXPECT_NEAR(q.x() * q.w(), 0.25, 1e-12);
  EXPECT_NEAR(q.y() * q.w(), 0.25, 1e-12);
  EXPECT_NEAR(q.z() * q.w(), 0.25, 1e-12);

  // The other order gives the other rotation: Rx(90) Rz(90) maps x->z.
  auto o = io::read_bvh(write_temp("xzy.bvh", one_joint_bvh("3 Xrotation Zrotation Yrotation", "90 90 0\n")));
  ASSERT_TRUE(o.ok()) << o.error().what();
  EXPECT_TRUE(transformed(o->clips[0].channels[0].rotation.values[0], 1, 0, 0).isApprox(Eigen::Vector3d(0, 0, 1), 1e-12));
}

TEST(Bvh, PositionChannelsAreAbsoluteAndAnyOrder) {
  auto r = io::read_bvh(write_temp("pos.bvh", one_joint_bvh("4 Yrotation Zposition Xposition Yposition",
                                                            "0 30 10 20\n90 31 11 21\n", 2)));
  ASSERT_TRUE(r.ok()) << r.error().what();
  const auto& ch = r->clips[0].channels[0];
  ASSERT_EQ(ch.translation.values.size(), 2u);
  EXPECT_TRUE(ch.translation.values[0].isApprox(Eigen::Vector3d(10, 20, 30)));
  EXPECT_TRUE(ch.translation.values[1].isApprox(Eigen::Vector3d(11, 21, 31)));
  EXPECT_DOUBLE_EQ(ch.translation.times[1], 0.5);
  EXPECT_TRUE(transformed(ch.rotation.values[1], 1, 0, 0).isApprox(Eigen::Vector3d(0, 0, -1), 1e-12));
  // Only some axes given: the others keep the OFFSET.
  auto p = io::read_bvh(write_temp("posx.bvh", one_joint_bvh("1 Xposition", "7\n")));
  ASSERT_TRUE(p.ok()) << p.error().what();
  EXPECT_TRUE(p->clips[0].channels[0].translation.values[0].isApprox(Eigen::Vector3d(7, 2, 3)));
  EXPECT_TRUE(p->clips[0].channels[0].rotation.empty());
  EXPECT_EQ(p->skeleton.size(), 3);
  EXPECT_EQ(p->skeleton.joints[2].name, "Arm_End");
  EXPECT_TRUE(p->skeleton.joints[2].rest.t.isApprox(Eigen::Vector3d(0, 2, 0)));
}

TEST(Bvh, BadInputIsRejectedWithOneLine) {
  const std::string h6 = "6 Xposition Yposition Zposition Zrotation Xrotation Yrotation";
  EXPECT_NE(error_of("nomotion.bvh", one_joint_bvh(h6, "").substr(0, one_joint_bvh(h6, "").find("MOTION")))
                .find("missing MOTION"),
            std::string::npos);
  EXPECT_NE(error_of("count.bvh", one_joint_bvh(h6, "0 0 0 0 0\n")).find("has 5 values, expected 6"), std::string::npos);
  EXPECT_NE(error_of("toomany.bvh", one_joint_bvh(h6, "0 0 0 0 0 0 0\n")).find("has 7 values"), std::string::npos);
  EXPECT_NE(error_of("channel.bvh", one_joint_bvh("3 Zrotation Wrotation Yrotation", "0 0 0\n")).find("unknown channel 'Wrotation'"),
            std::string::npos);
  EXPECT_NE(error_of("word.bvh", one_joint_bvh(h6, "0 0 0 0 zero 0\n")).find("not a number"), std::string::npos);
  EXPECT_NE(error_of("nan.bvh", one_joint_bvh(h6, "0 0 0 0 nan 0\n")).find("NaN"), std::string::npos);
  EXPECT_NE(error_of("time0.bvh", one_joint_bvh(h6, "0 0 0 0 0 0\n").replace(one_joint_bvh(h6, "").find("0.5"), 3, "0"))
                .find("frame time must be positive"),
            std::string::npos);
  EXPECT_NE(error_of("timeneg.bvh", one_joint_bvh(h6, "0 0 0 0 0 0\n").replace(one_joint_bvh(h6, "").find("0.5"), 3, "-0.5"))
                .find("frame time must be positive"),
            std::string::npos);
  // A short line in the middle is not a cut file: an error, even when the count is off.
  EXPECT_NE(error_of("short_mid.bvh", one_joint_bvh(h6, "0 0 0 0 0 0\n0 0 0\n0 0 0 0 0 0\n", 5)).find("has 3 values, expected 6"),
            std::string::npos);
  EXPECT_NE(error_of("dup.bvh", one_joint_bvh("2 Xrotation Xrotation", "0 0\n")).find("duplicate channel"), std::string::npos);
  EXPECT_NE(error_of("noframes.bvh", one_joint_bvh(h6, "", 0)).find("no frames"), std::string::npos);
  EXPECT_NE(error_of("hier.bvh", "HIERARCHY\nROOT A\n{\n OFFSET 0 0\n}\n").find("not a number"), std::string::npos);
  EXPECT_NE(error_of("open.bvh", "HIERARCHY\nROOT A\n{\n OFFSET 0 0 0\n").find("end of file"), std::string::npos);
  EXPECT_NE(error_of("notbvh.bvh", "hello\n").find("HIERARCHY"), std::string::npos);

  const fs::path bad = fs::path(CHIMERA_TEST_DIR) / "data/bad/wrong_values_per_frame.bvh";
  if (fs::exists(bad)) {
    auto r = io::load_model(bad);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("has 7 values, expected 9"), std::string::npos) << r.error().message;
  }
}

// Exported captures often get `Frames:` wrong: the frame lines present are used, with a warning.
TEST(Bvh, FrameCountMismatchLoadsTheLinesPresentWithAWarning) {
  const std::string h6 = "6 Xposition Yposition Zposition Zrotation Xrotation Yrotation";
  const std::string two = "0 0 0 0 0 0\n1 0 0 0 0 0\n";
  struct Case {
    const char* name;
    std::string text;
    size_t keys;
  };
  const std::vector<Case> cases = {
      {"high.bvh", one_joint_bvh(h6, two, 7), 2},                     // says 7, has 2
      {"low.bvh", one_joint_bvh(h6, two, 1), 2},                      // says 1, has 2
      {"cut.bvh", one_joint_bvh(h6, two + "2 0 0 0", 3), 2},          // cut inside the third line
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    std::vector<std::string> warnings;
    auto r = io::read_bvh(write_temp(c.name, c.text), &warnings);
    ASSERT_TRUE(r.ok()) << r.error().what();
    ASSERT_EQ(r->clips.size(), 1u);
    ASSERT_EQ(r->clips[0].channels.size(), 1u);
    EXPECT_EQ(r->clips[0].channels[0].translation.times.size(), c.keys);
    EXPECT_NEAR(r->clips[0].duration(), 0.5 * (c.keys - 1), 1e-12);
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_EQ(warnings[0].find('\n'), std::string::npos);
    EXPECT_EQ(warnings[0].rfind("'Frames: ", 0), 0u) << warnings[0];
    // load_model_with_warnings hands the same line to the app.
    auto l = io::load_model_with_warnings(write_temp(c.name, c.text));
    ASSERT_TRUE(l.ok());
    EXPECT_EQ(l->warnings, warnings);
  }
  // A count that agrees gives none.
  std::vector<std::string> warnings;
  ASSERT_TRUE(io::read_bvh(write_temp("ok.bvh", one_joint_bvh(h6, two, 2)), &warnings).ok());
  EXPECT_TRUE(warnings.empty());
}

// A root without position channels is an in-place capture: it loads, its root only turns.
TEST(Bvh, RootWithoutTranslationIsAnInPlaceCapture) {
  auto r = io::load_model(write_temp("inplace.bvh", one_joint_bvh("3 Zrotation Xrotation Yrotation", "0 0 0\n0 90 0\n", 2)));
  ASSERT_TRUE(r.ok()) << r.error().what();
  ASSERT_EQ(r->clips[0].channels.size(), 1u);
  EXPECT_TRUE(r->clips[0].channels[0].translation.empty());
  EXPECT_EQ(r->clips[0].channels[0].rotation.times.size(), 2u);
  const auto G = global_transforms(r->skeleton, sample_clip(r->skeleton, r->clips[0], 0.5));
  EXPECT_TRUE((G[0].block<3, 1>(0, 3).isApprox(Eigen::Vector3d(1, 2, 3))));  // stays at its OFFSET
}
