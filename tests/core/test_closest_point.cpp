// SPDX-License-Identifier: GPL-3.0-or-later
// closest_point_on_triangle against the optimality condition of a projection onto a convex set,
// and ClosestPointIndex against measuring every face.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "chimera/core/closest_point_index.hpp"
#include "chimera/core/closest_point_on_triangle.hpp"

#include "../shared/unit_cube.hpp"

using namespace chimera;
using Eigen::Vector3d;

namespace {

Vector3d random_point(std::mt19937& rng, double scale = 1.0) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return {u(rng), u(rng), u(rng)};
}

}  // namespace

TEST(ClosestPointOnTriangle, AnalyticRegions) {
  const Vector3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  // Above the face: the foot of the perpendicular.
  TrianglePoint t = closest_point_on_triangle({0.2, 0.3, 5}, a, b, c);
  EXPECT_NEAR((t.point - Vector3d(0.2, 0.3, 0)).norm(), 0, 1e-15);
  EXPECT_NEAR((t.barycentric - Vector3d(0.5, 0.2, 0.3)).norm(), 0, 1e-15);
  // Beyond a corner: the corner itself.
  t = closest_point_on_triangle({-1, -2, 0.5}, a, b, c);
  EXPECT_EQ(t.point, a);
  EXPECT_EQ(t.barycentric, Vector3d(1, 0, 0));
  t = closest_point_on_triangle({3, -0.5, 0}, a, b, c);
  EXPECT_EQ(t.point, b);
  // Beyond edge bc: its point at the foot of the perpendicular, (0.5, 0.5, 0).
  t = closest_point_on_triangle({2, 2, -1}, a, b, c);
  EXPECT_NEAR((t.point - Vector3d(0.5, 0.5, 0)).norm(), 0, 1e-15);
  EXPECT_NEAR((t.barycentric - Vector3d(0, 0.5, 0.5)).norm(), 0, 1e-15);
  // Beyond edge ac.
  t = closest_point_on_triangle({-1, 0.25, 0}, a, b, c);
  EXPECT_NEAR((t.point - Vector3d(0, 0.25, 0)).norm(), 0, 1e-15);
}

TEST(ClosestPointOnTriangle, RandomTrianglesSatisfyTheProjectionCondition) {
  // q is the projection of p onto the (convex) triangle iff (p - q) . (x - q) <= 0 for every x of
  // the triangle; the left side is linear in x, so checking the three corners is enough.
  std::mt19937 rng(17);
  for (int trial = 0; trial < 20000; ++trial) {
    const Vector3d a = random_point(rng), b = random_point(rng), c = random_point(rng), p = random_point(rng, 2);
    const TrianglePoint t = closest_point_on_triangle(p, a, b, c);
    const double scale = 1 + (p - t.point).norm();
    for (const Vector3d& x : {a, b, c}) EXPECT_LE((p - t.point).dot(x - t.point), 1e-12 * scale * scale);
    EXPECT_GE(t.barycentric.minCoeff(), -1e-12);
    EXPECT_NEAR(t.barycentric.sum(), 1.0, 1e-12);
    EXPECT_NEAR((t.barycentric[0] * a + t.barycentric[1] * b + t.barycentric[2] * c - t.point).norm(), 0, 1e-12);
  }
}

TEST(ClosestPointOnTriangle, DegenerateTriangleGivesAPointOfIt) {
  const Vector3d a(0, 0, 0), b(1, 0, 0), c(2, 0, 0);  // collinear
  const TrianglePoint t = closest_point_on_triangle({1.5, 1, 0}, a, b, c);
  EXPECT_TRUE(t.point.allFinite());
  EXPECT_NEAR(t.point.y(), 0, 1e-15);
  EXPECT_NEAR(t.point.z(), 0, 1e-15);
  EXPECT_GE(t.point.x(), -1e-15);
  EXPECT_LE(t.point.x(), 2 + 1e-15);
}

namespace {

// A triangle soup of n random triangles plus a closed cube sharing vertices (ties at corners).
void test_mesh(int n, MatrixX3d& V, MatrixX3i& F) {
  std::mt19937 rng(5);
  V.resize(3 * n + 8, 3);
  F.resize(n + 12, 3);
  for (int i = 0; i < n; ++i) {
    const Vector3d centre = random_point(rng, 3);
    for (int k = 0; k < 3; ++k) V.row(3 * i + k) = (centre + random_point(rng, 0.3)).transpose();
    F.row(i) << 3 * i, 3 * i + 1, 3 * i + 2;
  }
  const Mesh cube = test_shapes::unit_cube();
  V.bottomRows(8) = cube.V;
  F.bottomRows(12) = cube.F.array() + 3 * n;
}

// The brute-force answer: every face, the first at the smallest distance.
ClosestPointIndex::Hit brute_force(const MatrixX3d& V, const MatrixX3i& F, const Vector3d& p) {
  ClosestPointIndex::Hit best;
  best.squared_distance = std::numeric_limits<double>::infinity();
  for (int f = 0; f < F.rows(); ++f) {
    const TrianglePoint t = closest_point_on_triangle(p, V.row(F(f, 0)), V.row(F(f, 1)), V.row(F(f, 2)));
    const double d = (t.point - p).squaredNorm();
    if (d < best.squared_distance) best = {f, t.point, t.barycentric, d};
  }
  return best;
}

}  // namespace

TEST(ClosestPointIndex, SameAnswerAsEveryFace) {
  MatrixX3d V;
  MatrixX3i F;
  test_mesh(500, V, F);
  const ClosestPointIndex index(V, F);
  EXPECT_EQ(index.num_faces(), F.rows());
  std::mt19937 rng(11);
  std::vector<Vector3d> queries;
  for (int i = 0; i < 2000; ++i) queries.push_back(random_point(rng, 4));
  for (int v = 0; v < V.rows(); ++v) queries.push_back(V.row(v).transpose());  // exact ties at shared corners
  for (const Vector3d& p : queries) {
    const auto got = index.closest(p), want = brute_force(V, F, p);
    ASSERT_EQ(got.face, want.face) << p.transpose();
    EXPECT_EQ(got.squared_distance, want.squared_distance);
    EXPECT_EQ(got.point, want.point);
    EXPECT_EQ(got.barycentric, want.barycentric);
    EXPECT_EQ(index.distance(p), std::sqrt(want.squared_distance));
  }
}

TEST(ClosestPointIndex, CubeCornerTiesGoToTheLowestFace) {
  const Mesh cube = test_shapes::unit_cube();
  const ClosestPointIndex index(cube.V, cube.F);
  // Outside beyond corner 6 = (1,1,1): every face at that corner is at the same distance; face 2
  // (4,5,6) is the first of them.
  const auto h = index.closest({2, 2, 2});
  EXPECT_EQ(h.face, 2);
  EXPECT_EQ(h.point, Vector3d(1, 1, 1));
  EXPECT_DOUBLE_EQ(h.squared_distance, 3.0);
  // Inside: the nearest side plane, here x = 1 at distance 0.1.
  EXPECT_NEAR(index.distance({0.9, 0.5, 0.45}), 0.1, 1e-15);
}

TEST(ClosestPointIndex, EmptyMesh) {
  const ClosestPointIndex index(MatrixX3d(0, 3), MatrixX3i(0, 3));
  EXPECT_EQ(index.closest({0, 0, 0}).face, -1);
  EXPECT_TRUE(std::isinf(index.distance({0, 0, 0})));
}
