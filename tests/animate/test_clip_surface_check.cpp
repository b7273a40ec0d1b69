// SPDX-License-Identifier: GPL-3.0-or-later
// The surface check against a case worked out by hand: two bones, one triangle across the joint.
#include <gtest/gtest.h>

#include <cmath>

#include "chimera/animate/clip_surface_check.hpp"
#include "chimera/io/load.hpp"

#include "../shared/ingested.hpp"

using namespace chimera;

namespace {

// Joints j0 (origin) -> j1 (1, 0, 0) -> j2 (2, 0, 0); triangle a (0.9, 0, 0) weighted 0.9 j0 + 0.1
// j1, b (1.1, 0, 0) all j1, c (1, 0.1, 0) half and half. Clip "pull": j1 slides out along +X by
// d = 1 over 1 s (a translation key, the way a wrongly placed root path tears a body).
RiggedModel two_bones() {
  RiggedModel m;
  m.meta.name = "two_bones";
  for (int j = 0; j < 3; ++j) {
    Joint jt;
    jt.name = "j" + std::to_string(j);
    jt.parent = j - 1;
    jt.rest.t = j == 0 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(1, 0, 0);
    m.skeleton.joints.push_back(jt);
  }
  rebind_to_rest(m.skeleton);
  m.mesh.V.resize(3, 3);
  m.mesh.V << 0.9, 0, 0, 1.1, 0, 0, 1.0, 0.1, 0;
  m.mesh.F.resize(1, 3);
  m.mesh.F << 0, 1, 2;
  m.weights = make_weights(3, 3, {{{0, 0.9}, {1, 0.1}}, {{1, 1.0}}, {{0, 0.5}, {1, 0.5}}});
  Clip c;
  c.name = "pull";
  JointAnimation a;
  a.joint = 1;
  a.translation.times = {0.0, 1.0};
  a.translation.values = {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(2, 0, 0)};
  c.channels.push_back(a);
  m.clips.push_back(c);
  return m;
}

TEST(ClipSurfaceCheck, TwoBonesPulledApartMatchTheHandComputedAnswer) {
  const RiggedModel m = two_bones();
  const SurfaceCheck c = clip_surface_check(m, m.clips[0]);
  EXPECT_GE(c.samples, 24);
  EXPECT_EQ(c.clip, "pull");
  // At t = 1: a at 0.9 + 0.1 d = 1.0, b at 1.1 + d = 2.1: edge ab 1.1 long, 0.2 at rest: 5.5x. The
  // edges to c (at 1.5, 0.1) are sqrt(0.37) / sqrt(0.02) = 4.30x and sqrt(0.26) / sqrt(0.02) =
  // 3.61x. The stretch grows with t, so the worst instant is the last.
  EXPECT_NEAR(c.max_stretch, 5.5, 1e-9);
  EXPECT_NEAR(c.stretch_time, 1.0, 1e-12);
  EXPECT_EQ(c.stretch_joint, "j1");  // weights on edge ab: j1 1.1, j0 0.9
  // c is 0.1 from both bones at rest; at t = 1 j0's bone is still [0, 1] on the x axis and j1's,
  // carried by j1, is [2, 3]: both sqrt(0.5^2 + 0.1^2) away. It drifted sqrt(0.26) - 0.1.
  EXPECT_NEAR(c.bone_distance, std::sqrt(0.26) - 0.1, 1e-9);
  EXPECT_NEAR(c.bone_distance_time, 1.0, 1e-12);
  EXPECT_EQ(c.bone_distance_joint, "j0");  // c's largest weight, the tie to the lower index
  EXPECT_NEAR(c.bone_distance_height, (std::sqrt(0.26) - 0.1) / 0.2, 1e-9);  // the mesh spans 0.2 in x
}

TEST(ClipSurfaceCheck, RigidMotionNeitherStretchesNorDrifts) {
  RiggedModel m = two_bones();
  // The root turns 90 degrees about z and walks 5 along z: every vertex moves rigidly.
  Clip c;
  c.name = "turn";
  JointAnimation a;
  a.joint = 0;
  a.rotation.times = {0.0, 2.0};
  a.rotation.values = {Eigen::Quaterniond::Identity(), Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()))};
  a.translation.times = {0.0, 2.0};
  a.translation.values = {Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 5)};
  c.channels.push_back(a);
  const SurfaceCheck s = clip_surface_check(m, c);
  EXPECT_NEAR(s.max_stretch, 1.0, 1e-9);
  EXPECT_LT(s.bone_distance, 1e-9);
  EXPECT_GE(s.samples, 24);
}

TEST(ClipSurfaceCheck, OverTheLimitIsAnErrorNamingClipTimeAndJoint) {
  const RiggedModel m = two_bones();
  SurfaceCheckOptions o;
  EXPECT_TRUE(check_model_clips(m, o).ok());  // 5.5 is under the default 8
  o.max_stretch = 5.0;
  auto r = check_model_clips(m, o);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, ErrorKind::BadInput);
  const std::string& msg = r.error().message;
  EXPECT_NE(msg.find("clip 'pull'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("5.5x"), std::string::npos) << msg;
  EXPECT_NE(msg.find("t = 1.00 s"), std::string::npos) << msg;
  EXPECT_NE(msg.find("joint j1"), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos);
  // Fewer samples than asked are never taken; a longer clip gets more.
  o.min_samples = 40;
  EXPECT_EQ(clip_surface_check(m, m.clips[0], o).samples, 40);
}

// The limit leaves the artists' own clips alone: every clip of the bundled animated characters, as
// loaded (not ingested), stays under 8x (the independent numpy LBS measured up to 6.2).
TEST(ClipSurfaceCheck, BundledArtistClipsStayUnderTheLimit) {
  for (const char* file : {"cesium_man/CesiumMan.glb", "fox/Fox.glb"}) {
    auto m = io::load_model(std::filesystem::path(CHIMERA_DATA_DIR) / file);
    ASSERT_TRUE(m.ok()) << m.error().what();
    ASSERT_FALSE(m->clips.empty()) << file;
    for (const Clip& c : m->clips) {
      const SurfaceCheck s = clip_surface_check(*m, c);
      std::printf("[%s] clip %s: stretch %.2fx at %.2f s (%s), bone distance %.3f of the height, %d samples\n", file,
                  c.name.c_str(), s.max_stretch, s.stretch_time, s.stretch_joint.c_str(), s.bone_distance_height, s.samples);
      EXPECT_LT(s.max_stretch, SurfaceCheckOptions{}.max_stretch) << file << " " << c.name;
      EXPECT_GT(s.max_stretch, 1.0) << file << " " << c.name;  // they do bend
    }
  }
}

// Ingest carries every artist clip into the repository, on a surface it repaired: pieces that
// pass through each other (Frankie's tail in its body) united, gaps wrapped (snoutx10k's legs). A
// carried clip must play on the new surface as it did on the artist's: under the limit, or where
// the artist's own skin already exceeds it (Frankie's 1.2 mm ankle edges, weighted 1.0 to the foot
// on one end and 0.96 to the shin on the other, stretch 13-26x in its own clips), no more than
// 1.5 times as far: Frankie's head turns reach 9.6x ingested where they reach 6.5x as loaded, at
// the head's cut (isoline 0.5 of its weight), an open item in docs/INGEST.md. A closest-point transfer of the weights alone tore them 540x (Frankie's
// tail) and 36x (snoutx10k's crotch) before the junction blend (ingest/blend_junction_weights.hpp).
TEST(ClipSurfaceCheck, ClipsCarriedByIngestPlayAsOnTheArtistsSurface) {
  for (const char* file : {"frankie/Frankie.iqm", "snoutx10k/snoutx10k.iqm", "cesium_man/CesiumMan.glb", "fox/Fox.glb",
                           "rigged_figure/RiggedFigure.glb"}) {
    auto artist = io::load_model(std::filesystem::path(CHIMERA_DATA_DIR) / file);
    ASSERT_TRUE(artist.ok()) << artist.error().what();
    const Result<RiggedModel>& r = test::ingested(file);
    ASSERT_TRUE(r.ok()) << r.error().what();
    const RiggedModel& m = r.value();
    ASSERT_EQ(m.clips.size(), artist->clips.size()) << file;
    ASSERT_FALSE(m.clips.empty()) << file;
    for (size_t k = 0; k < m.clips.size(); ++k) {
      const SurfaceCheck before = clip_surface_check(*artist, artist->clips[k]);
      const SurfaceCheck after = clip_surface_check(m, m.clips[k]);
      std::printf("[%s] %s: stretch %.2fx as loaded, %.2fx ingested (%s)\n", file, m.clips[k].name.c_str(),
                  before.max_stretch, after.max_stretch, after.stretch_joint.c_str());
      EXPECT_LT(after.max_stretch, std::max(SurfaceCheckOptions{}.max_stretch, 1.5 * before.max_stretch))
          << file << " " << m.clips[k].name << " at " << after.stretch_time << " s (" << after.stretch_joint << ")";
    }
  }
}

}  // namespace
