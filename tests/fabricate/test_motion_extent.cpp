// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "chimera/fabricate/motion_extent.hpp"

using namespace chimera;

TEST(MotionExtent, SumsFrobeniusOfRotationAwayFromRest) {
  Skeleton s;
  s.joints.resize(2);
  s.joints[0].name = "a";
  s.joints[1].name = "b";
  s.joints[1].parent = 0;
  s.joints[1].rest.r = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  std::vector<Pose> poses;
  for (double t : {0.0, 0.5, 1.0}) {
    Pose p = rest_pose(s);
    p[1].r = s.joints[1].rest.r * Eigen::Quaterniond(Eigen::AngleAxisd(t, Eigen::Vector3d::UnitX()));
    p[0].t = Eigen::Vector3d(5, 0, 0);  // translation is not articulation
    poses.push_back(p);
  }
  const auto rho = motion_extent(s, poses);
  EXPECT_NEAR(rho[0], 0.0, 1e-12);
  EXPECT_NEAR(rho[1], 4 * (1 - std::cos(0.5)) + 4 * (1 - std::cos(1.0)), 1e-9);
}
