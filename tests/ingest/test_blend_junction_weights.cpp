// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <cmath>

#include "chimera/core/closest_point_index.hpp"
#include "chimera/ingest/blend_junction_weights.hpp"
#include "chimera/ingest/transfer_weights.hpp"

using namespace chimera;

namespace {

// An open tube along x: `rings` rings of `around` vertices, spaced h apart, radius 1; ring k at
// x = (k - (rings - 1) / 2) h, every quad split by the same diagonal.
Mesh tube(int rings, int around, double h) {
  Mesh m;
  m.V.resize(rings * around, 3);
  for (int k = 0; k < rings; ++k)
    for (int a = 0; a < around; ++a) {
      const double t = 2 * M_PI * a / around;
      m.V.row(k * around + a) << (k - (rings - 1) / 2.0) * h, std::cos(t), std::sin(t);
    }
  m.F.resize(2 * (rings - 1) * around, 3);
  int f = 0;
  for (int k = 0; k + 1 < rings; ++k)
    for (int a = 0; a < around; ++a) {
      const int p = k * around + a, q = k * around + (a + 1) % around;
      m.F.row(f++) << p, q, q + around;
      m.F.row(f++) << p, q + around, p + around;
    }
  return m;
}

double weight(const SkinWeights& W, int v, int joint) { return W.coeff(v, joint); }

}  // namespace

// On a tube whose left half follows joint 0 and right half joint 1, the harmonic blend of the
// band around the middle ring is linear in x between the band's two neighbouring rings (the
// analytic answer: x is harmonic for this graph, the diagonals' pairs cancelling).
TEST(BlendJunctionWeights, BandOnATubeIsTheLinearRampBetweenItsNeighbours) {
  const int rings = 21, around = 16;
  const double h = 0.1;
  const Mesh m = tube(rings, around, h);
  std::vector<std::vector<Influence>> rows(m.V.rows());
  for (int v = 0; v < m.V.rows(); ++v) rows[v] = {{v / around <= 10 ? 0 : 1, 1.0}};
  const SkinWeights W = make_weights(static_cast<int>(m.V.rows()), 2, rows);
  std::vector<int> seeds;
  for (int a = 0; a < around; ++a) seeds.push_back(10 * around + a);
  JunctionBlendOptions o;
  const double diag = std::sqrt(std::pow((rings - 1) * h, 2) + 8.0);
  o.radius = 3.5 * h / diag;  // rings 7..13 (3 either side of the seeds)
  const BlendedWeights b = blend_weights_around(m.V, m.F, W, seeds, o);
  EXPECT_EQ(b.blended_vertices, 7 * around);
  for (int v = 0; v < m.V.rows(); ++v) {
    const int k = v / around;
    const double expected = k <= 6 ? 0.0 : k >= 14 ? 1.0 : (k - 6) / 8.0;
    EXPECT_NEAR(weight(b.weights, v, 1), expected, 1e-9) << "ring " << k;
    EXPECT_NEAR(weight(b.weights, v, 0) + weight(b.weights, v, 1), 1.0, 1e-12);
  }
}

// A band that reaches no vertex outside it has no boundary values: its weights are kept.
TEST(BlendJunctionWeights, ABandWithNothingAroundItKeepsItsWeights) {
  const Mesh m = tube(5, 8, 0.1);
  std::vector<std::vector<Influence>> rows(m.V.rows());
  for (int v = 0; v < m.V.rows(); ++v) rows[v] = {{v % 2, 1.0}};
  const SkinWeights W = make_weights(static_cast<int>(m.V.rows()), 2, rows);
  JunctionBlendOptions o;
  o.radius = 10;
  const BlendedWeights b = blend_weights_around(m.V, m.F, W, {0}, o);
  EXPECT_EQ(b.blended_vertices, 0);
  EXPECT_TRUE(b.weights.isApprox(W));
}

// Junction edges are found where the new surface joins two source pieces skinned apart, and not
// where one source sheet changes its weights sharply (a rigid figure's artist skin).
TEST(BlendJunctionWeights, JunctionsJoinSheetsNotSharpSkinOnOneSheet) {
  const int rings = 11, around = 12;
  const Mesh whole = tube(rings, around, 0.1);
  // The source: the same tube cut into two pieces at the middle ring (ring 5 duplicated), left on
  // joint 0, right on joint 1.
  Mesh src;
  const int half = 6 * around;
  src.V.resize(2 * half, 3);
  src.V.topRows(half) = whole.V.topRows(half);
  src.V.bottomRows(half) = whole.V.middleRows(5 * around, half);
  std::vector<Eigen::RowVector3i> faces;
  for (int f = 0; f < whole.F.rows(); ++f) {
    const int lo = whole.F.row(f).minCoeff() / around;
    if (lo < 5) faces.push_back(whole.F.row(f));
    else faces.push_back(whole.F.row(f).array() - 5 * around + half);
  }
  src.F.resize(static_cast<int>(faces.size()), 3);
  for (size_t i = 0; i < faces.size(); ++i) src.F.row(static_cast<int>(i)) = faces[i];
  std::vector<std::vector<Influence>> srows(src.V.rows());
  for (int v = 0; v < src.V.rows(); ++v) srows[v] = {{v < half ? 0 : 1, 1.0}};
  const SkinWeights Ws = make_weights(static_cast<int>(src.V.rows()), 2, srows);
  // The new surface: the whole tube, its weights carried over by closest point. Ring 5 lies on
  // both pieces and takes the first's (the lower face index), so the jump is from ring 5 to 6.
  const ClosestPointIndex pieces(src.V, src.F);
  const SkinWeights Wt = transfer_weights(pieces, src.F, Ws, src.V, whole.V);
  for (int v = 0; v < whole.V.rows(); ++v) ASSERT_NEAR(weight(Wt, v, 1), v / around <= 5 ? 0.0 : 1.0, 1e-12) << v;
  const auto found = junction_edges(pieces, src.V, src.F, whole.V, whole.F, Wt);
  // Every edge from ring 5 to ring 6: the axial edges and the diagonals, 2 per quad.
  EXPECT_EQ(static_cast<int>(found.size()), 2 * around);
  for (const auto& [a, b] : found) {
    EXPECT_EQ(std::min(a, b) / around, 5);
    EXPECT_EQ(std::max(a, b) / around, 6);
  }
  // The same sharp change made by the artist on one sheet: left alone.
  std::vector<std::vector<Influence>> drows(whole.V.rows());
  for (int v = 0; v < whole.V.rows(); ++v) drows[v] = {{v / around <= 5 ? 0 : 1, 1.0}};
  const SkinWeights Wd = make_weights(static_cast<int>(whole.V.rows()), 2, drows);
  const ClosestPointIndex one(whole.V, whole.F);
  EXPECT_TRUE(junction_edges(one, whole.V, whole.F, whole.V, whole.F, Wd).empty());
  // And end to end: the blend replaces the band's rows, convex combinations of the two joints.
  const BlendedWeights b = blend_junction_weights(pieces, src.V, src.F, whole.V, whole.F, Wt);
  EXPECT_EQ(b.junction_edges, 2 * around);
  EXPECT_GT(b.blended_vertices, 2 * around);
  for (int v = 0; v < whole.V.rows(); ++v) {
    const double w0 = weight(b.weights, v, 0), w1 = weight(b.weights, v, 1);
    EXPECT_GE(w0, 0);
    EXPECT_GE(w1, 0);
    EXPECT_NEAR(w0 + w1, 1.0, 1e-12);
  }
  // Neighbouring rings now differ by at most a step of the ramp, not by the whole jump.
  for (int k = 0; k + 1 < rings; ++k)
    EXPECT_LT(std::abs(weight(b.weights, (k + 1) * around, 1) - weight(b.weights, k * around, 1)), 0.5) << k;
}
