// SPDX-License-Identifier: GPL-3.0-or-later
// Wing flap, tail sway and layering them.
#include <gtest/gtest.h>

#include "chimera/animate/gait.hpp"
#include "chimera/animate/layer_clips.hpp"
#include "chimera/animate/tail_sway.hpp"
#include "chimera/animate/wing_flap.hpp"
#include "synthetic_rigs.hpp"

using namespace chimera;

namespace {

Eigen::Vector3d at(const RiggedModel& m, const Clip& c, double t, int j) {
  return global_transforms(m.skeleton, sample_clip(m.skeleton, c, t))[j].block<3, 1>(0, 3);
}

TEST(WingFlap, TipsRiseAndFallMirroredAndBodyStays) {
  test::CreatureSpec spec;
  spec.wings = true;
  const RiggedModel m = test::creature(spec);
  auto c = wing_flap(m);
  ASSERT_TRUE(c.ok()) << c.error().what();
  const int tl = m.skeleton.find("wing2.L"), tr = m.skeleton.find("wing2.R"), chest = m.skeleton.find("chest");
  const double rest_y = rest_global_transforms(m.skeleton)[tl](1, 3);
  double lo = 1e9, hi = -1e9;
  const WingFlapOptions o;
  for (int i = 0; i <= 60; ++i) {
    const double t = o.period * i / 30;
    const Eigen::Vector3d l = at(m, *c, t, tl), r = at(m, *c, t, tr);
    EXPECT_NEAR(l.y(), r.y(), 1e-9);   // in phase
    EXPECT_NEAR(l.x(), -r.x(), 1e-9);  // mirrored
    lo = std::min(lo, l.y()), hi = std::max(hi, l.y());
    EXPECT_NEAR((at(m, *c, t, chest) - rest_global_transforms(m.skeleton)[chest].block<3, 1>(0, 3)).norm(), 0, 1e-12);
  }
  EXPECT_GT(hi - rest_y, 0.3);
  EXPECT_LT(lo - rest_y, -0.3);
}

TEST(WingFlap, NoWingsIsBadInput) {
  auto c = wing_flap(test::creature());
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().message.find("no wings"), std::string::npos);
}

TEST(TailSway, TipSwingsSideToSideAtConstantHeight) {
  const RiggedModel m = test::creature();
  auto c = tail_sway(m);
  ASSERT_TRUE(c.ok()) << c.error().what();
  const int tip = m.skeleton.find("tail2");
  const double y0 = rest_global_transforms(m.skeleton)[tip](1, 3);
  double lo = 1e9, hi = -1e9;
  for (int i = 0; i <= 40; ++i) {
    const Eigen::Vector3d p = at(m, *c, c->duration() * i / 40, tip);
    EXPECT_NEAR(p.y(), y0, 1e-9);  // about the up axis only
    lo = std::min(lo, p.x()), hi = std::max(hi, p.x());
  }
  EXPECT_GT(hi, 0.05);
  EXPECT_LT(lo, -0.05);
  RiggedModel tailless = test::creature({2, false, false});
  EXPECT_FALSE(tail_sway(tailless).ok());
}

TEST(LayerClips, BaseKeepsItsJointsAndLayersAddTheirs) {
  test::CreatureSpec spec;
  spec.wings = true;
  const RiggedModel m = test::creature(spec);
  auto g = gait(m);
  auto t = tail_sway(m);
  auto w = wing_flap(m);
  ASSERT_TRUE(g.ok() && t.ok() && w.ok());
  const Clip all = layer_clips(g->clip, {*t, *w});
  EXPECT_EQ(all.channels.size(), g->clip.channels.size() + t->channels.size() + w->channels.size());
  const Clip again = layer_clips(g->clip, {g->clip});
  EXPECT_EQ(again.channels.size(), g->clip.channels.size());
}

}  // namespace
