// SPDX-License-Identifier: GPL-3.0-or-later
// convex_hull_2d against the defining property (every point on the inner side of every hull edge,
// strictly convex, counter-clockwise, vertices taken from the input) and a hand-made square;
// signed_distance_to_convex_polygon against distances worked out by hand.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "chimera/core/convex_polygon.hpp"

using namespace chimera;
using Eigen::Vector2d;

namespace {
double cross(const Vector2d& o, const Vector2d& a, const Vector2d& b) {
  const Vector2d u = a - o, v = b - o;
  return u.x() * v.y() - u.y() * v.x();
}
}  // namespace

TEST(ConvexHull2d, SquareWithInteriorEdgeAndRepeatedPoints) {
  const std::vector<Vector2d> pts = {{0.5, 0.5}, {1, 1}, {0, 0}, {1, 0}, {0, 1}, {0.5, 0}, {1, 1}, {0.2, 0.7}};
  const std::vector<Vector2d> want = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};  // (0.5, 0) is collinear: dropped
  EXPECT_EQ(convex_hull_2d(pts), want);
  EXPECT_EQ(convex_hull_2d({{2, 1}, {1, 1}, {2, 1}}), (std::vector<Vector2d>{{1, 1}, {2, 1}}));
}

TEST(ConvexHull2d, RandomPointsSatisfyTheDefinition) {
  std::mt19937 rng(9);
  std::normal_distribution<double> g(0, 1);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<Vector2d> pts(5 + trial * 7);
    for (auto& p : pts) p = {g(rng), g(rng)};
    const auto hull = convex_hull_2d(pts);
    ASSERT_GE(hull.size(), 3u);
    for (size_t i = 0; i < hull.size(); ++i) {
      const Vector2d &a = hull[i], &b = hull[(i + 1) % hull.size()], &c = hull[(i + 2) % hull.size()];
      EXPECT_GT(cross(a, b, c), 0);  // strictly convex, counter-clockwise
      EXPECT_NE(std::find(pts.begin(), pts.end(), a), pts.end());
      for (const auto& p : pts) EXPECT_GE(cross(a, b, p), -1e-12);  // nothing outside
    }
  }
}

TEST(SignedDistanceToConvexPolygon, HandComputed) {
  const std::vector<Vector2d> sq = {{0, 0}, {2, 0}, {2, 2}, {0, 2}};
  EXPECT_DOUBLE_EQ(signed_distance_to_convex_polygon(sq, {1, 1}), 1.0);
  EXPECT_DOUBLE_EQ(signed_distance_to_convex_polygon(sq, {0.5, 1.2}), 0.5);
  EXPECT_DOUBLE_EQ(signed_distance_to_convex_polygon(sq, {3, 1}), -1.0);
  EXPECT_DOUBLE_EQ(signed_distance_to_convex_polygon(sq, {5, 6}), -5.0);  // to the corner (2, 2)
  // A segment and a point have no inside.
  EXPECT_DOUBLE_EQ(signed_distance_to_convex_polygon({{0, 0}, {2, 0}}, {1, 0.5}), -0.5);
  EXPECT_DOUBLE_EQ(signed_distance_to_convex_polygon({{1, 1}}, {4, 5}), -5.0);
  EXPECT_TRUE(std::isinf(signed_distance_to_convex_polygon({}, {0, 0})));
}
