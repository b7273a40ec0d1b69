// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <random>

#include "chimera/core/point_segment_distance.hpp"

using namespace chimera;

TEST(PointSegmentDistance, AnalyticCases) {
  const Eigen::Vector2d a(0, 0), b(2, 0);
  EXPECT_DOUBLE_EQ(point_segment_distance(Eigen::Vector2d(1, 3), a, b), 3.0);   // above the interior
  EXPECT_DOUBLE_EQ(point_segment_distance(Eigen::Vector2d(-3, 4), a, b), 5.0);  // beyond a: to a
  EXPECT_DOUBLE_EQ(point_segment_distance(Eigen::Vector2d(5, 4), a, b), 5.0);   // beyond b: to b
  EXPECT_DOUBLE_EQ(point_segment_distance(Eigen::Vector2d(1, 0), a, b), 0.0);   // on it
  EXPECT_DOUBLE_EQ(point_segment_distance(Eigen::Vector3d(1, 2, 2), Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(1, 0, 0)),
                   std::sqrt(8.0));  // degenerate segment: the distance to its one point
}

TEST(PointSegmentDistance, EqualsTheMinimumOverDenseSamplesOfTheSegment) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-2, 2);
  for (int k = 0; k < 500; ++k) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng)), a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng));
    double brute = 1e300;
    for (int i = 0; i <= 4000; ++i) brute = std::min(brute, (p - (a + (b - a) * (i / 4000.0))).norm());
    const double d = point_segment_distance(p, a, b);
    EXPECT_LE(d, brute + 1e-12);                          // never farther than a sampled point
    EXPECT_GE(d, brute - (b - a).norm() / 4000.0 - 1e-12);  // and within one sample step of them
  }
}
