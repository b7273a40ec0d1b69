// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include "chimera/animate/gait.hpp"
#include "../shared/ingested.hpp"
#include "synthetic_rigs.hpp"

using namespace chimera;

namespace {

struct GaitCase {
  int pairs;
  GaitKind kind;
};

class Gait : public ::testing::TestWithParam<GaitCase> {};

// Samples between keys too (interpolation must not let the foot slide or sink either).
void check_gait(const RiggedModel& m, GaitKind kind, size_t legs) {
  GaitOptions o;
  o.kind = kind;
  o.cycles = 2;
  auto g = gait(m, o);
  ASSERT_TRUE(g.ok()) << g.error().what();
  ASSERT_EQ(g->legs.size(), legs);
  const double H = test::body_height(m.skeleton), tol = 0.05 * H;
  const double D = g->clip.duration();
  ASSERT_GT(D, 0.0);
  int stance_samples = 0;
  double worst = 0, lowest = 1e300, highest_swing = 0;
  std::vector<double> root_z;
  for (int i = 0; i <= 400; ++i) {
    const double t = D * i / 400;
    const auto G = global_transforms(m.skeleton, sample_clip(m.skeleton, g->clip, t));
    root_z.push_back(G[0](2, 3));
    for (size_t l = 0; l < g->legs.size(); ++l) {
      const Eigen::Vector3d foot = G[g->legs[l].foot].block<3, 1>(0, 3);
      lowest = std::min(lowest, foot.y());
      const int k = g->stance_of(static_cast<int>(l), t);
      if (k < 0) {
        highest_swing = std::max(highest_swing, foot.y());
        continue;
      }
      ++stance_samples;
      worst = std::max(worst, (foot - g->plants[l][k]).norm());
    }
  }
  EXPECT_GT(stance_samples, 400);
  EXPECT_LT(worst, tol) << "stance foot moved " << worst << " (body height " << H << ")";
  EXPECT_GE(lowest, -1e-9) << "a foot went below the ground";
  EXPECT_GT(highest_swing, 0.05 * H) << "swing feet never lift";
  EXPECT_GT(root_z.back() - root_z.front(), 0.5 * H) << "the body does not walk forward";
  for (size_t i = 1; i < root_z.size(); ++i) ASSERT_GE(root_z[i], root_z[i - 1] - 1e-12);
}

TEST_P(Gait, StanceFeetStayPlantedAndNeverSinkBelowGround) {
  test::CreatureSpec spec;
  spec.leg_pairs = GetParam().pairs;
  check_gait(test::creature(spec), GetParam().kind, static_cast<size_t>(2 * spec.leg_pairs));
}

TEST(GaitReal, IngestedManAndFoxWalkAndTrotWithPlantedFeet) {
  for (const char* file : {"man/man.off", "fox/Fox.glb"}) {
    const Result<RiggedModel>& m = test::ingested(file);
    ASSERT_TRUE(m.ok()) << file << ": " << m.error().what();
    SCOPED_TRACE(file);
    const size_t legs = std::string(file).find("fox") != std::string::npos ? 4 : 2;
    check_gait(m.value(), GaitKind::Walk, legs);
    check_gait(m.value(), GaitKind::Trot, legs);
  }
}

INSTANTIATE_TEST_SUITE_P(LegPairs, Gait,
                         ::testing::Values(GaitCase{1, GaitKind::Walk}, GaitCase{2, GaitKind::Walk},
                                           GaitCase{3, GaitKind::Walk}, GaitCase{1, GaitKind::Trot},
                                           GaitCase{2, GaitKind::Trot}, GaitCase{3, GaitKind::Trot}),
                         [](const auto& info) {
                           return std::to_string(2 * info.param.pairs) + "legs_" +
                                  (info.param.kind == GaitKind::Walk ? "walk" : "trot");
                         });

TEST(GaitPhases, TrotMovesDiagonalsTogetherAndWalkSpreadsFourBeats) {
  test::CreatureSpec spec;
  const RiggedModel m = test::creature(spec);
  GaitOptions o;
  o.kind = GaitKind::Trot;
  auto trot = gait(m, o);
  ASSERT_TRUE(trot.ok());
  // Legs in skeleton order: hind L, hind R, fore L, fore R.
  ASSERT_EQ(trot->legs.size(), 4u);
  EXPECT_NEAR(trot->legs[0].phase, trot->legs[3].phase, 1e-12);  // hind L with fore R
  EXPECT_NEAR(trot->legs[1].phase, trot->legs[2].phase, 1e-12);
  EXPECT_NEAR(std::abs(trot->legs[0].phase - trot->legs[1].phase), 0.5, 1e-12);
  auto walk = gait(m);
  ASSERT_TRUE(walk.ok());
  std::vector<double> p;
  for (const auto& l : walk->legs) p.push_back(l.phase);
  std::sort(p.begin(), p.end());
  for (size_t i = 1; i < p.size(); ++i) EXPECT_NEAR(p[i] - p[i - 1], 0.25, 1e-12);
}

TEST(GaitErrors, NoLegsIsBadInput) {
  RiggedModel m = test::creature();
  for (auto& j : m.skeleton.joints)
    if (j.label.find("leg") != std::string::npos) j.label = "torso";
  auto g = gait(m);
  ASSERT_FALSE(g.ok());
  EXPECT_EQ(g.error().kind, ErrorKind::BadInput);
  EXPECT_NE(g.error().message.find("no legs"), std::string::npos);
}

}  // namespace
