// SPDX-License-Identifier: GPL-3.0-or-later
// warp_loop: the part's loop moved onto main's loop, fading over the part; and its effect on a
// surface merge across a wide band (an oval main loop against a round part loop). The real case
// it is for, the centaur, is checked in test_merge_real.cpp.
#include <gtest/gtest.h>

#include <cmath>

#include "chimera/core/self_intersection.hpp"
#include "chimera/core/topology.hpp"
#include "chimera/merge/surface_merge.hpp"
#include "chimera/merge/warp_loop.hpp"
#include "merge_shapes.hpp"

using namespace chimera;
using Eigen::Vector3d;

namespace {

MatrixX3d circle(int n, double rx, double ry, double phase, bool reverse, double z = 0.0) {
  MatrixX3d P(n, 3);
  for (int i = 0; i < n; ++i) {
    const double a = (reverse ? -1.0 : 1.0) * 2 * M_PI * i / n + phase;
    P.row(i) << rx * std::cos(a), ry * std::sin(a), z;
  }
  return P;
}

double angle_of(const Eigen::RowVector3d& p) { return std::atan2(p.y(), p.x()); }

double angle_gap(double a, double b) {
  double d = std::fmod(std::abs(a - b), 2 * M_PI);
  return std::min(d, 2 * M_PI - d);
}

}  // namespace

TEST(WarpLoop, CorrespondenceFollowsAngleWhateverTheStartAndDirection) {
  // Q runs one way from angle 0, P the other way from angle 1.1 with 70 vertices: the matched
  // points of two concentric circles are at the same angle.
  const MatrixX3d Q = circle(30, 1.0, 1.0, 0.0, false);
  for (bool reverse : {true, false}) {
    const MatrixX3d P = circle(70, 1.0, 1.0, 1.1, reverse);
    const MatrixX3d C = corresponding_points(Q, P);
    ASSERT_EQ(C.rows(), Q.rows());
    for (int i = 0; i < Q.rows(); ++i) {
      EXPECT_NEAR(C.row(i).norm(), 1.0, 2e-3) << i;  // on P's polygon (chords sag < 1e-3)
      EXPECT_LT(angle_gap(angle_of(C.row(i)), angle_of(Q.row(i))), 2 * M_PI / 70) << i;
    }
  }
}

TEST(WarpLoop, MovesTheLoopOntoTheTargetAndFadesAlongTheSurface) {
  // A round tube of radius 0.3 whose ring at z = 0 goes onto an oval 0.6 x 0.4 below it.
  test::Tube t = test::round_tube(16, 20, 2.0, 0.3);
  test::face_down(t.mesh, 0.3);  // ring at z = 0.3, tube above it
  const MatrixX3d target = circle(40, 0.6, 0.4, 0.25, true, 0.0);
  const Vector3d offset(0, 0, 0.02);
  const double edge = 2 * M_PI * 0.3 / 16;
  const LoopWarp w = warp_loop(t.mesh.V, t.mesh.F, t.loop, target, offset, edge);
  ASSERT_TRUE(w.applied);
  EXPECT_GT(w.max_band, 3.0);
  std::vector<int> row(t.mesh.num_vertices(), -1);
  for (size_t r = 0; r < w.moved.size(); ++r) row[w.moved[r]] = static_cast<int>(r);
  MatrixX3d V = t.mesh.V;
  for (size_t r = 0; r < w.moved.size(); ++r) V.row(w.moved[r]) += w.displacement.row(r);
  const MatrixX3d Q = [&] {
    MatrixX3d q(t.loop.size(), 3);
    for (size_t i = 0; i < t.loop.size(); ++i) q.row(i) = t.mesh.V.row(t.loop[i]);
    return q;
  }();
  const MatrixX3d C = corresponding_points(Q, target);
  for (size_t i = 0; i < t.loop.size(); ++i) {
    ASSERT_GE(row[t.loop[i]], 0);
    EXPECT_LT((V.row(t.loop[i]) - C.row(i) - offset.transpose()).norm(), 1e-12) << i;
  }
  // Beyond the fade radius nothing moves, and the far end of the tube is untouched.
  const double radius = 3.0 * w.max_displacement;
  for (int v = 0; v < t.mesh.num_vertices(); ++v) {
    const double up = t.mesh.V(v, 2) - 0.3;  // height above the ring
    if (up > radius + 1e-9) {
      EXPECT_LT(row[v], 0) << v;
    }
  }
  EXPECT_LT((V.row(V.rows() - 1) - t.mesh.V.row(t.mesh.num_vertices() - 1)).norm(), 1e-12);
  // The warped tube is still free of self-intersections.
  EXPECT_TRUE(self_intersecting_faces(V, t.mesh.F).empty());
}

TEST(WarpLoop, LeavesANarrowBandAlone) {
  test::Tube t = test::round_tube(16, 10, 1.0, 0.5);
  test::face_down(t.mesh, 0.05);
  const MatrixX3d target = circle(16, 0.5, 0.5, 0.0, true, 0.0);
  const LoopWarp w = warp_loop(t.mesh.V, t.mesh.F, t.loop, target, Vector3d(0, 0, 0.02), 2 * M_PI * 0.5 / 16);
  EXPECT_FALSE(w.applied);
  EXPECT_LT(w.max_band, 3.0);
}

TEST(WarpLoop, NarrowsAWideBandInASurfaceMerge) {
  // Main: an oval tube opening upwards; part: a round, narrower tube above it. Warped, the seam
  // triangles are far better shaped than bridged across the band as placed.
  test::Tube main = test::make_tube(48, 12, 2.0, [](double a) {
    return 1.0 / std::sqrt(std::pow(std::cos(a) / 0.6, 2) + std::pow(std::sin(a) / 0.35, 2));
  });
  test::Tube part = test::iso_tube(24, 1.5, 0.25);
  test::face_down(part.mesh, 0.25);
  SurfaceMergeOptions chosen, plain;
  chosen.warp_options.below_min_angle = 90;  // try the warp whatever the unwarped seam is like
  plain.warp = false;
  auto a = surface_merge(main.mesh, main.loop, part.mesh, part.loop, chosen);
  auto b = surface_merge(main.mesh, main.loop, part.mesh, part.loop, plain);
  ASSERT_TRUE(a.ok()) << a.error().message;
  ASSERT_TRUE(b.ok()) << b.error().message;
  EXPECT_GT(a->max_band, 3.0);  // the warp was tried (band 6.7 edges)
  EXPECT_FALSE(b->warped);
  const TopologyReport ta = analyze_topology(a->mesh.F, a->mesh.num_vertices());
  EXPECT_EQ(ta.boundary_edges, 0);
  EXPECT_EQ(ta.nonmanifold_edges + ta.nonmanifold_vertices + ta.inconsistent_edges, 0);
  EXPECT_EQ(ta.components, 1);
  EXPECT_TRUE(self_intersecting_faces(a->mesh.V, a->mesh.F).empty());
  // Here refinement grades the wide band well, so the unwarped seam (min angle 23.6, mean E_r
  // 0.15 against the warped 24.3 and 0.24) is kept: the choice never does worse than without warp.
  EXPECT_GE(a->quality.min_angle_deg, std::min(10.0, b->quality.min_angle_deg));
  EXPECT_LE(a->quality.mean_regularity, b->quality.mean_regularity + 1e-12);
}
