// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include "chimera/fabricate/prune_joints.hpp"

using namespace chimera;

namespace {
// root - spine - {armL - handL, armR - handR}, spine2 right next to spine.
Skeleton chain() {
  Skeleton s;
  auto add = [&](const std::string& n, int p) {
    Joint j;
    j.name = n;
    j.parent = p;
    s.joints.push_back(j);
  };
  add("root", -1);    // 0
  add("spine", 0);    // 1
  add("spine2", 1);   // 2
  add("armL", 2);     // 3
  add("handL", 3);    // 4
  add("armR", 2);     // 5
  add("handR", 5);    // 6
  add("tail", 0);     // 7
  return s;
}
}  // namespace

TEST(PruneJoints, AppliesTheThreeRulesAndKeepsPairsAndCriticalJoints) {
  const Skeleton s = chain();
  std::vector<JointFacts> f(s.size());
  for (int j = 0; j < s.size(); ++j) {
    f[j].rho = 1.0;
    f[j].poses = 3;
    f[j].section_area = 500;
    f[j].sphere.radius = 5;
    f[j].sphere.centre = Eigen::Vector3d(0, 40.0 * j, 0);
  }
  f[2].sphere.centre = f[1].sphere.centre + Eigen::Vector3d(0, 8, 0);  // 8 < 1.2 (5 + 5)
  f[2].rho = 0.5;                                                      // moves less than spine
  f[3].mirror = 5;
  f[5].mirror = 3;
  f[4].mirror = 6;
  f[6].mirror = 4;
  f[3].critical = f[5].critical = true;
  f[3].part = "arm.L";
  f[5].part = "arm.R";
  f[4].section_area = 20;  // left hand too thin: both hands go
  f[7].rho = 0.01;         // a static tail
  f[7].user = false;
  auto d = prune_joints(s, f);
  EXPECT_TRUE(d[0].keep);
  EXPECT_TRUE(d[1].keep) << d[1].reason;
  EXPECT_FALSE(d[2].keep);
  EXPECT_NE(d[2].reason.find("rule 1"), std::string::npos) << d[2].reason;
  EXPECT_TRUE(d[3].keep && d[5].keep);
  EXPECT_NE(d[3].reason.find("critical"), std::string::npos);
  EXPECT_FALSE(d[4].keep);
  EXPECT_FALSE(d[6].keep);  // its mirror's section decides for both
  EXPECT_NE(d[6].reason.find("rule 3"), std::string::npos) << d[6].reason;
  EXPECT_FALSE(d[7].keep);
  EXPECT_NE(d[7].reason.find("rule 2"), std::string::npos);
  f[7].user = true;
  d = prune_joints(s, f);
  EXPECT_TRUE(d[7].keep);
  EXPECT_EQ(d[7].reason, "named by the user");
}
