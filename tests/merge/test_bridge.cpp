// SPDX-License-Identifier: GPL-3.0-or-later
// The bridge search is exact: against exhaustive enumeration on tiny loops, against one full
// dynamic programme per start on medium ones, and invariant under renumbering the loops.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <limits>
#include <map>
#include <random>

#include "chimera/merge/boundary_plane.hpp"
#include "chimera/merge/bridge_triangulation.hpp"
#include "merge_shapes.hpp"

using namespace chimera;

namespace {

// A wobbly loop around the z axis at height z, running clockwise seen from +z when `down` (the
// main side: mesh below, opening up) and anticlockwise otherwise, with random unit normals.
BridgeLoop random_loop(std::mt19937& rng, int k, double z, double radius, bool down) {
  std::uniform_real_distribution<double> u(-1, 1);
  BridgeLoop L;
  L.points.resize(k, 3);
  L.edge_normals.resize(k, 3);
  L.vertex_normals.resize(k, 3);
  const double phase = u(rng) * M_PI;
  for (int i = 0; i < k; ++i) {
    const double a = (down ? -1 : 1) * (2 * M_PI * (i + 0.3 * u(rng)) / k) + phase;
    const double r = radius * (1 + 0.25 * u(rng));
    L.points.row(i) << r * std::cos(a), r * std::sin(a), z + 0.2 * u(rng);
    const Eigen::Vector3d radial(std::cos(a), std::sin(a), 0);
    L.vertex_normals.row(i) = (radial + 0.5 * Eigen::Vector3d(u(rng), u(rng), u(rng))).normalized().transpose();
    L.edge_normals.row(i) = (radial + 0.5 * Eigen::Vector3d(u(rng), u(rng), u(rng))).normalized().transpose();
  }
  return L;
}

double path_cost(const BridgeLoop& P, const BridgeLoop& Q, const std::vector<std::array<int, 3>>& tris) {
  double c = 0;
  for (const auto& t : tris) c += bridge_triangle_cost(P, Q, t);
  return c;
}

// Triangles of the strip that pairs p_sp with q_sq first and takes `steps` (0: P, 1: Q), walking
// P forwards and Q backwards as the header documents.
std::vector<std::array<int, 3>> strip(int m, int n, int sp, int sq, const std::vector<int>& steps) {
  std::vector<std::array<int, 3>> t;
  int i = sp, k = sq;
  for (int s : steps) {
    if (s == 0) {
      t.push_back({(i + 1) % m, i, m + k});
      i = (i + 1) % m;
    } else {
      const int k2 = (k + n - 1) % n;
      t.push_back({m + k, m + k2, i});
      k = k2;
    }
  }
  return t;
}

double exhaustive_min(const BridgeLoop& P, const BridgeLoop& Q) {
  const int m = P.size(), n = Q.size();
  double best = std::numeric_limits<double>::infinity();
  for (int sp = 0; sp < m; ++sp)
    for (int sq = 0; sq < n; ++sq)
      for (int mask = 0; mask < (1 << (m + n)); ++mask) {
        if (__builtin_popcount(mask) != n) continue;
        std::vector<int> steps(m + n);
        for (int b = 0; b < m + n; ++b) steps[b] = (mask >> b) & 1;
        best = std::min(best, path_cost(P, Q, strip(m, n, sp, sq, steps)));
      }
  return best;
}

// The cheapest strip for each start by a plain full-grid DP: the reference for Maes' search.
double per_start_dp_min(const BridgeLoop& P, const BridgeLoop& Q) {
  const int m = P.size(), n = Q.size();
  double best = std::numeric_limits<double>::infinity();
  for (int sq = 0; sq < n; ++sq) {
    std::vector<double> D((m + 1) * (n + 1), std::numeric_limits<double>::infinity());
    auto at = [&](int i, int j) -> double& { return D[i * (n + 1) + j]; };
    at(0, 0) = 0;
    for (int i = 0; i <= m; ++i)
      for (int j = 0; j <= n; ++j) {
        const int pi = i % m, qk = ((sq - j) % n + n) % n, qk2 = (qk + n - 1) % n;
        if (i < m) at(i + 1, j) = std::min(at(i + 1, j), at(i, j) + bridge_triangle_cost(P, Q, {(pi + 1) % m, pi, m + qk}));
        if (j < n) at(i, j + 1) = std::min(at(i, j + 1), at(i, j) + bridge_triangle_cost(P, Q, {m + qk, m + qk2, pi}));
      }
    best = std::min(best, at(m, n));
  }
  return best;
}

}  // namespace

TEST(Bridge, EquationsOnKnownTriangles) {
  const Eigen::Vector3d a(0, 0, 0), b(1, 0, 0), c(0.5, std::sqrt(3.0) / 2, 0);
  EXPECT_NEAR(triangle_regularity(a, b, c), 0.0, 1e-12);
  EXPECT_NEAR(triangle_regularity(a, b, Eigen::Vector3d(2, 0, 0)), 1.0, 1e-12);  // collinear
  EXPECT_NEAR(triangle_regularity(a, a, a), 1.0, 1e-12);
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(normal_consistency(z, z, z, z), 0.0, 1e-12);
  EXPECT_NEAR(normal_consistency(z, -z, -z, -z), 6.0, 1e-12);
  EXPECT_NEAR(merge_energy(2.0, 0.5, 0.2), 0.9, 1e-12);
}

TEST(Bridge, MatchesExhaustiveEnumerationOnTinyLoops) {
  std::mt19937 rng(7);
  int cases = 0;
  for (int m = 3; m <= 5; ++m)
    for (int n = 3; n <= 5; ++n)
      for (int rep = 0; rep < 12; ++rep) {
        const BridgeLoop P = random_loop(rng, m, 0.0, 1.0, true);
        const BridgeLoop Q = random_loop(rng, n, 0.6, 0.8, false);
        auto b = bridge_triangulation(P, Q);
        ASSERT_TRUE(b.ok()) << b.error().what();
        ASSERT_EQ(b->triangles.size(), static_cast<size_t>(m + n));
        EXPECT_NEAR(b->cost, path_cost(P, Q, b->triangles), 1e-9);
        EXPECT_NEAR(b->cost, exhaustive_min(P, Q), 1e-9) << "m=" << m << " n=" << n << " rep=" << rep;
        ++cases;
      }
  EXPECT_EQ(cases, 108);
}

TEST(Bridge, DivideAndConquerEqualsOneDpPerStart) {
  std::mt19937 rng(11);
  // Lopsided sizes make the optimal paths hug the band edges (long runs in one row or column).
  for (auto [m, n] : {std::pair{7, 23}, {20, 20}, {31, 12}, {40, 9}, {16, 37}, {3, 40}, {10, 200}, {60, 4}})
    for (int rep = 0; rep < 3; ++rep) {
      const BridgeLoop P = random_loop(rng, m, 0.0, 1.0, true);
      const BridgeLoop Q = random_loop(rng, n, 0.4, 1.1, false);
      auto b = bridge_triangulation(P, Q);
      ASSERT_TRUE(b.ok());
      EXPECT_NEAR(b->cost, path_cost(P, Q, b->triangles), 1e-9);
      EXPECT_NEAR(b->cost, per_start_dp_min(P, Q), 1e-9) << m << "x" << n;
    }
}

TEST(Bridge, EveryLoopEdgeUsedOnceAgainstItsMesh) {
  std::mt19937 rng(3);
  const BridgeLoop P = random_loop(rng, 13, 0.0, 1.0, true);
  const BridgeLoop Q = random_loop(rng, 29, 0.5, 1.0, false);
  auto b = bridge_triangulation(P, Q);
  ASSERT_TRUE(b.ok());
  const int m = 13, n = 29;
  // The bridge must traverse p_i+1 -> p_i and q_k+1 -> q_k (the meshes own p_i -> p_i+1 and
  // q_k -> q_k+1), each exactly once, and every bridge edge twice in opposite directions.
  std::map<std::pair<int, int>, int> he;
  for (const auto& t : b->triangles)
    for (int k = 0; k < 3; ++k) ++he[{t[k], t[(k + 1) % 3]}];
  for (int i = 0; i < m; ++i) EXPECT_EQ((he[{(i + 1) % m, i}]), 1);
  for (int k = 0; k < n; ++k) EXPECT_EQ((he[{m + (k + 1) % n, m + k}]), 1);
  for (const auto& [e, c] : he) {
    EXPECT_EQ(c, 1);
    const bool loop_edge = (e.first < m) == (e.second < m);
    if (!loop_edge) EXPECT_EQ((he.count({e.second, e.first})), 1u);
  }
}

TEST(Bridge, CostDoesNotDependOnWhereTheLoopsAreNumberedFrom) {
  std::mt19937 rng(5);
  const BridgeLoop P = random_loop(rng, 17, 0.0, 1.0, true);
  const BridgeLoop Q = random_loop(rng, 26, 0.5, 1.0, false);
  auto base = bridge_triangulation(P, Q);
  ASSERT_TRUE(base.ok());
  auto rotate = [](const BridgeLoop& L, int s) {
    BridgeLoop R = L;
    const int k = L.size();
    for (int i = 0; i < k; ++i) {
      R.points.row(i) = L.points.row((i + s) % k);
      R.edge_normals.row(i) = L.edge_normals.row((i + s) % k);
      R.vertex_normals.row(i) = L.vertex_normals.row((i + s) % k);
    }
    return R;
  };
  for (int sp : {0, 5, 16})
    for (int sq : {0, 1, 13, 25}) {
      auto b = bridge_triangulation(rotate(P, sp), rotate(Q, sq));
      ASSERT_TRUE(b.ok());
      EXPECT_NEAR(b->cost, base->cost, 1e-9) << sp << " " << sq;
    }
}

TEST(Bridge, NaiveZipIsAValidStripButNoCheaper) {
  std::mt19937 rng(9);
  for (int rep = 0; rep < 10; ++rep) {
    const BridgeLoop P = random_loop(rng, 10 + rep, 0.0, 1.0, true);
    const BridgeLoop Q = random_loop(rng, 30 - rep, 0.5, 1.0, false);
    auto z = naive_zip_bridge(P, Q);
    auto b = bridge_triangulation(P, Q);
    ASSERT_TRUE(z.ok() && b.ok());
    EXPECT_EQ(z->triangles.size(), b->triangles.size());
    EXPECT_NEAR(z->cost, path_cost(P, Q, z->triangles), 1e-9);
    EXPECT_LE(b->cost, z->cost + 1e-12);
  }
}

TEST(Bridge, RejectsShortOrMismatchedLoops) {
  std::mt19937 rng(1);
  BridgeLoop P = random_loop(rng, 5, 0, 1, true);
  BridgeLoop Q = random_loop(rng, 5, 1, 1, false);
  BridgeLoop two = P;
  two.points.conservativeResize(2, 3);
  two.edge_normals.conservativeResize(2, 3);
  two.vertex_normals.conservativeResize(2, 3);
  auto r = bridge_triangulation(two, Q);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("at least 3"), std::string::npos);
  BridgeLoop bad = Q;
  bad.edge_normals.conservativeResize(4, 3);
  EXPECT_FALSE(bridge_triangulation(P, bad).ok());
  bad = Q;
  bad.points(2, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(bridge_triangulation(P, bad).ok());
  EXPECT_TRUE(std::isnan(bridge_triangle_cost(P, Q, {0, 2, 5})));  // p_0, p_2 are not consecutive
}

TEST(Bridge, MakeBridgeLoopChecksDirectionAndBoundary) {
  test::Tube t = test::round_tube(12, 3, 1.0);
  std::vector<int> loop = t.loop;
  EXPECT_FALSE(make_bridge_loop(t.mesh.V, t.mesh.F, loop).ok());  // the tube is on its right
  std::reverse(loop.begin(), loop.end());
  auto L = make_bridge_loop(t.mesh.V, t.mesh.F, loop);
  ASSERT_TRUE(L.ok()) << L.error().what();
  for (int i = 0; i < L->size(); ++i) {
    // Side faces of a round tube: normals radial, so perpendicular to the axis.
    EXPECT_NEAR(L->edge_normals(i, 2), 0.0, 1e-9);
    EXPECT_NEAR(L->vertex_normals.row(i).norm(), 1.0, 1e-9);
  }
  std::vector<int> inner = {12, 13, 14};  // not a boundary loop
  EXPECT_FALSE(make_bridge_loop(t.mesh.V, t.mesh.F, inner).ok());
}

TEST(BoundaryPlane, FitsATiltedCircleAndShiftsAway) {
  test::Tube t = test::round_tube(40, 2, 1.0, 2.0);
  std::vector<int> loop(t.loop.rbegin(), t.loop.rend());  // mesh on the left
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  test::transform(t.mesh, R, Eigen::Vector3d(1, 2, 3));
  const BoundaryPlane p = fit_boundary_plane(t.mesh.V, loop);
  EXPECT_LT((p.centroid - Eigen::Vector3d(1, 2, 3)).norm(), 1e-9);
  // Right-handed about the loop: into the tube, i.e. along its -z axis.
  EXPECT_NEAR(p.normal.dot(R * -Eigen::Vector3d::UnitZ()), 1.0, 1e-9);
  EXPECT_NEAR(p.rms_distance, 0.0, 1e-9);
  EXPECT_NEAR(p.diameter, 4.0, 1e-9);

  BoundaryPlane main;  // a main loop right at the opening: shift the whole gap into the tube's direction
  main.centroid = p.centroid;
  EXPECT_LT((gap_shift(p, main, 0.1) - 0.1 * p.normal).norm(), 1e-12);
  main.centroid = p.centroid - 0.3 * p.normal;  // already 0.3 in front: nothing to do
  EXPECT_LT(gap_shift(p, main, 0.1).norm(), 1e-12);
  main.centroid = p.centroid - 0.04 * p.normal;
  EXPECT_LT((gap_shift(p, main, 0.1) - 0.06 * p.normal).norm(), 1e-12);
}
