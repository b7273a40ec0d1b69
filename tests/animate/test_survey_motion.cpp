// SPDX-License-Identifier: GPL-3.0-or-later
// The standing clip: legs keep their rest pose (so the feet stay planted), the head looks left and
// right, the arms rise in turn, the tail sways; a skeleton with nothing to move is refused.
#include <gtest/gtest.h>

#include "chimera/animate/survey_motion.hpp"
#include "synthetic_rigs.hpp"

using namespace chimera;

namespace {
Eigen::Vector3d at(const RiggedModel& m, const Clip& c, double t, int j) {
  return global_transforms(m.skeleton, sample_clip(m.skeleton, c, t))[j].block<3, 1>(0, 3);
}
}  // namespace

TEST(SurveyMotion, LegsStayHeadLooksArmsRiseInTurn) {
  test::CreatureSpec spec;
  spec.upper_body = true;  // a centaur: legs, tail, and a human torso with head and arms
  const RiggedModel m = test::creature(spec);
  auto c = survey_motion(m);
  ASSERT_TRUE(c.ok()) << c.error().what();
  const auto rest = rest_global_transforms(m.skeleton);
  const SurveyOptions o;
  double head_lo = 1e9, head_hi = -1e9, tail_lo = 1e9, tail_hi = -1e9;
  const int head = m.skeleton.find("head"), tail = m.skeleton.find("tail2");
  const int hand_l = m.skeleton.find("hand.L"), hand_r = m.skeleton.find("hand.R");
  ASSERT_GE(head, 0);
  ASSERT_GE(hand_l, 0);
  double l_up = -1e9, r_up = -1e9;
  for (int i = 0; i <= 40; ++i) {
    const double t = o.period * i / 40;
    const auto G = global_transforms(m.skeleton, sample_clip(m.skeleton, *c, t));
    for (int j = 0; j < m.skeleton.size(); ++j) {
      const std::string& lab = m.skeleton.joints[j].label;
      if (lab.rfind("leg", 0) == 0 || lab.rfind("foreleg", 0) == 0 || lab.rfind("hindleg", 0) == 0)
        EXPECT_LT((G[j] - rest[j]).norm(), 1e-9) << m.skeleton.joints[j].name << " at " << t;
    }
    const Eigen::Vector3d h = at(m, *c, t, head);
    head_lo = std::min(head_lo, h.x()), head_hi = std::max(head_hi, h.x());
    const Eigen::Vector3d tt = at(m, *c, t, tail);
    tail_lo = std::min(tail_lo, tt.x()), tail_hi = std::max(tail_hi, tt.x());
    // Which hand is higher than at rest: never both by much at once.
    const double dl = at(m, *c, t, hand_l).y() - rest[hand_l](1, 3), dr = at(m, *c, t, hand_r).y() - rest[hand_r](1, 3);
    EXPECT_LT(std::min(dl, dr), 1e-9);
    l_up = std::max(l_up, dl), r_up = std::max(r_up, dr);
  }
  EXPECT_GT(head_hi - head_lo, 0.05);  // looks to both sides
  EXPECT_GT(tail_hi - tail_lo, 0.05);
  EXPECT_GT(l_up, 0.05);
  EXPECT_GT(r_up, 0.05);
}

TEST(SurveyMotion, NothingToMoveIsBadInput) {
  RiggedModel m;
  test::add_joint(m.skeleton, "hips", -1, "torso", Eigen::Vector3d(0, 1, 0));
  test::add_joint(m.skeleton, "thigh", 0, "leg.L", Eigen::Vector3d(0.2, 1, 0));
  test::localize(m.skeleton);
  auto c = survey_motion(m);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().message.find("survey"), std::string::npos);
}
