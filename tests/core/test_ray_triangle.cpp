// SPDX-License-Identifier: GPL-3.0-or-later
// ray_triangle_intersection against hits computed by hand and against the plane-and-barycentrics
// definition.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "chimera/core/ray_triangle.hpp"

using namespace chimera;
using Eigen::Vector3d;

TEST(RayTriangle, HandComputedHits) {
  const Vector3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  auto h = ray_triangle_intersection({0.2, 0.3, -1}, {0, 0, 1}, a, b, c);
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->t, 1.0, 1e-15);
  EXPECT_NEAR(h->u, 0.2, 1e-15);
  EXPECT_NEAR(h->v, 0.3, 1e-15);
  h = ray_triangle_intersection({0.2, 0.3, 1}, {0, 0, -2}, a, b, c);  // from the other side, |d| = 2
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->t, 0.5, 1e-15);
  EXPECT_FALSE(ray_triangle_intersection({0.2, 0.3, 1}, {0, 0, 1}, a, b, c));   // pointing away (t < 0)
  EXPECT_FALSE(ray_triangle_intersection({0.8, 0.8, -1}, {0, 0, 1}, a, b, c));  // beyond edge bc
  EXPECT_FALSE(ray_triangle_intersection({0.2, 0.3, 1}, {1, 0, 0}, a, b, c));   // parallel
  EXPECT_FALSE(ray_triangle_intersection({0.2, 0.3, -1}, {0, 0, 1}, a, b, Vector3d(2, 0, 0)));  // degenerate
}

TEST(RayTriangle, RandomRaysAgreeWithThePlaneDefinition) {
  // Independently: the ray meets the plane n . x = n . a at t = n . (a - o) / n . d, and the hit
  // is inside when its barycentrics (from signed sub-areas) are all non-negative.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  auto rnd = [&] { return Vector3d(u(rng), u(rng), u(rng)); };
  int hits = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const Vector3d a = rnd(), b = rnd(), c = rnd(), o = 2 * rnd();
    const Vector3d d = (a + b + c) / 3 + 0.5 * rnd() - o;  // towards the triangle, give or take
    const Vector3d n = (b - a).cross(c - a);
    const double t = n.dot(a - o) / n.dot(d);
    const Vector3d x = o + t * d;
    const double area = n.squaredNorm();
    const double wa = (c - b).cross(x - b).dot(n) / area, wb = (a - c).cross(x - c).dot(n) / area,
                 wc = (b - a).cross(x - a).dot(n) / area;
    const double margin = 1e-7;  // away from edges, where rounding may decide either way
    const auto h = ray_triangle_intersection(o, d, a, b, c);
    if (t > margin && wa > margin && wb > margin && wc > margin) {
      ASSERT_TRUE(h);
      ++hits;
      EXPECT_NEAR(h->t, t, 1e-9 * (1 + std::abs(t)));
      EXPECT_NEAR(h->u, wb, 1e-9);
      EXPECT_NEAR(h->v, wc, 1e-9);
    } else if (t < -margin || wa < -margin || wb < -margin || wc < -margin) {
      EXPECT_FALSE(h);
    }
  }
  EXPECT_GT(hits, 1000);
}
