// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include "chimera/animate/gait.hpp"
#include "chimera/animate/named_poses.hpp"
#include "synthetic_rigs.hpp"

using namespace chimera;

TEST(NamedPoses, RestThenEvenKeysOfEveryClip) {
  RiggedModel m = test::creature();
  auto g = gait(m);
  ASSERT_TRUE(g.ok());
  m.clips.push_back(g->clip);
  const auto poses = named_poses(m, {3});
  ASSERT_EQ(poses.size(), 4u);
  EXPECT_EQ(poses[0].name, "rest");
  const double D = g->clip.duration();
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(poses[1 + i].clip, "walk");
    EXPECT_NEAR(poses[1 + i].time, D * i / 3, 1e-12);
    const auto expect = sample_clip(m.skeleton, g->clip, D * i / 3);
    for (int j = 0; j < m.skeleton.size(); ++j) EXPECT_LT(poses[1 + i].local[j].r.angularDistance(expect[j].r), 1e-12);
  }
  // Different keys are different poses.
  EXPECT_GT(poses[1].local[m.skeleton.find("hindleg0.L_hip")].r.angularDistance(poses[2].local[m.skeleton.find("hindleg0.L_hip")].r), 0.01);
}

TEST(NamedPoses, SamplePosesIncludesTheEndWhenAsked) {
  RiggedModel m = test::creature();
  auto g = gait(m);
  ASSERT_TRUE(g.ok());
  m.clips.push_back(g->clip);
  auto p = sample_poses(m, "walk", 5, true);
  ASSERT_TRUE(p.ok());
  EXPECT_NEAR(p->back().time, g->clip.duration(), 1e-12);
  auto bad = sample_poses(m, "run", 5);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("no clip named 'run'"), std::string::npos);
  EXPECT_FALSE(sample_poses(m, "walk", 0).ok());
}
