// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <cmath>

#include "chimera/fabricate/fit_joint_sphere.hpp"

using namespace chimera;

TEST(FitJointSphere, RecoversSphereOfDominatedVerticesOnly) {
  const Eigen::Vector3d c(1, 2, 3);
  const double r = 0.7;
  std::vector<std::vector<Influence>> inf;
  MatrixX3d V(400, 3);
  for (int i = 0; i < 400; ++i) {
    const double t = std::acos(1 - 2 * (i + 0.5) / 300.0 * (i < 300)), p = i * 2.399963;
    if (i < 300) {
      V.row(i) = (c + r * Eigen::Vector3d(std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t))).transpose();
      inf.push_back({{0, 0.9}, {1, 0.1}});
    } else {  // far away points weighted below the threshold must not count
      V.row(i) = Eigen::Vector3d(10 + i, 0, 0).transpose();
      inf.push_back({{0, 0.7}, {1, 0.3}});
    }
  }
  const auto W = make_weights(400, 2, inf);
  const auto s = fit_joint_sphere(V, W, 0, Eigen::Vector3d::Zero());
  EXPECT_TRUE(s.fitted);
  EXPECT_EQ(s.support, 300);
  EXPECT_NEAR((s.centre - c).norm(), 0.0, 1e-6);
  EXPECT_NEAR(s.radius, r, 1e-6);
  const auto none = fit_joint_sphere(V, W, 1, Eigen::Vector3d(4, 4, 4));
  EXPECT_EQ(none.support, 0);
  EXPECT_EQ(none.centre, Eigen::Vector3d(4, 4, 4));
}
