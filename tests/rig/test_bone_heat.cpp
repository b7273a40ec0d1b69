// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numeric>
#include <random>
#include <tuple>

#include "chimera/core/geometry.hpp"
#include "chimera/core/topology.hpp"
#include "chimera/core/vertex_adjacency.hpp"
#include "chimera/rig/bone_heat.hpp"
#include "chimera/rig/bone_segments.hpp"
#include "chimera/rig/bone_visibility.hpp"
#include "chimera/rig/cotangent_laplacian.hpp"
#include "chimera/rig/dirty_region.hpp"

#include "../shared/capped_cylinder.hpp"
#include "../shared/voxel_surface.hpp"

using namespace chimera;
using chimera::test_shapes::capped_cylinder;
using chimera::test_shapes::voxel_surface;

namespace {

// Two legs (round, radius 0.3, centres x = -0.5 and 0.5, y in [0, 2]) under a box body
// (x in [-0.9, 0.9], y in [2, 3], z in [-0.4, 0.4]). Built from voxels, then the legs' square sections
// are warped radially into discs, blending back to the identity within 0.08 of the square.
Mesh two_legs() {
  const double h = 0.1;
  Mesh m = voxel_surface(18, 30, 8, h, Eigen::Vector3d(-0.9, 0.0, -0.4), [](int i, int j, int k) {
    if (j >= 20) return true;
    const bool in_z = k >= 1 && k < 7;
    return in_z && ((i >= 1 && i < 7) || (i >= 11 && i < 17));
  });
  const double s = 0.3, margin = 0.08;
  for (int v = 0; v < m.num_vertices(); ++v) {
    if (m.V(v, 1) > 2.0 + 1e-9) continue;
    for (double cx : {-0.5, 0.5}) {
      const Eigen::Vector2d p(m.V(v, 0) - cx, m.V(v, 2));
      const double rinf = p.cwiseAbs().maxCoeff(), r2 = p.norm();
      if (rinf >= s + margin || r2 == 0) continue;
      const double k = rinf / r2;
      const double t = rinf <= s ? 0.0 : (rinf - s) / margin;
      const Eigen::Vector2d q = p * ((1 - t) * k + t);
      m.V(v, 0) = cx + q.x();
      m.V(v, 2) = q.y();
    }
  }
  return m;
}

// Radius 0.15, height 3: long against its radius, so each bone's weight plateaus near 1.
Mesh test_cylinder() { return capped_cylinder(0.15, 3.0, 32, 60, 4); }

// A skeleton from (name, parent, model-space position), bound at rest.
Skeleton chain(const std::vector<std::tuple<std::string, int, Eigen::Vector3d>>& joints) {
  Skeleton s;
  for (const auto& [name, parent, pos] : joints) {
    Joint j;
    j.name = name;
    j.parent = parent;
    j.rest.t = parent < 0 ? pos : Eigen::Vector3d(pos - std::get<2>(joints[parent]));
    s.joints.push_back(j);
  }
  rebind_to_rest(s);
  return s;
}

Skeleton cylinder_chain() {
  return chain({{"lower", -1, {0, 0.6, 0}}, {"middle", 0, {0, 1.5, 0}}, {"upper", 1, {0, 2.4, 0}}});
}

// Leg bones at x = left and x = right (the legs' centres are -0.5 and 0.5).
Skeleton legs_skeleton(double left = -0.5, double right = 0.5) {
  return chain({{"hips", -1, {0, 2.5, 0}},
                {"hip.L", 0, {left, 2.0, 0}},
                {"knee.L", 1, {left, 1.0, 0}},
                {"ankle.L", 2, {left, 0.4, 0}},
                {"hip.R", 0, {right, 2.0, 0}},
                {"knee.R", 4, {right, 1.0, 0}},
                {"ankle.R", 5, {right, 0.4, 0}}});
}

void expect_valid_weights(const SkinWeights& W, int nv, int nj) {
  ASSERT_EQ(W.rows(), nv);
  ASSERT_EQ(W.cols(), nj);
  EXPECT_EQ(validate_weights(W, 1e-9), "");
  for (int v = 0; v < W.outerSize(); ++v) {
    int n = 0;
    for (SkinWeights::InnerIterator it(W, v); it; ++it) {
      EXPECT_GT(it.value(), 0.0);
      ++n;
    }
    EXPECT_GT(n, 0) << "vertex " << v << " has no weight";
  }
}

double max_abs_difference(const SkinWeights& a, const SkinWeights& b) {
  const SkinWeights d = a - b;
  double m = 0;
  for (int k = 0; k < d.outerSize(); ++k)
    for (SkinWeights::InnerIterator it(d, k); it; ++it) m = std::max(m, std::abs(it.value()));
  return m;
}

}  // namespace

TEST(CotangentLaplacian, LinearFunctionIsHarmonicOnFlatGrid) {
  const int n = 12;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  MatrixX3d V(n * n, 3);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const bool interior = i > 0 && j > 0 && i < n - 1 && j < n - 1;
      V.row(i * n + j) << i + (interior ? jitter(rng) : 0.0), j + (interior ? jitter(rng) : 0.0), 0.0;
    }
  MatrixX3i F(2 * (n - 1) * (n - 1), 3);
  int f = 0;
  for (int i = 0; i + 1 < n; ++i)
    for (int j = 0; j + 1 < n; ++j) {
      const int a = i * n + j, b = a + n, c = a + n + 1, d = a + 1;
      if ((i + j) % 2) {
        F.row(f++) << a, b, c;
        F.row(f++) << a, c, d;
      } else {
        F.row(f++) << a, b, d;
        F.row(f++) << b, c, d;
      }
    }
  const Eigen::SparseMatrix<double> L = cotangent_laplacian(V, F);
  const Eigen::VectorXd lin = 2.0 * V.col(0) - 3.0 * V.col(1) + Eigen::VectorXd::Ones(n * n);
  const Eigen::VectorXd Llin = L * lin;
  const Eigen::VectorXd L1 = L * Eigen::VectorXd::Ones(n * n);
  for (int i = 1; i < n - 1; ++i)
    for (int j = 1; j < n - 1; ++j) EXPECT_NEAR(Llin(i * n + j), 0.0, 1e-10);
  EXPECT_LT(L1.cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((Eigen::SparseMatrix<double>(L.transpose()) - L).norm(), 1e-12);
  // Some boundary vertex sees a non-zero Laplacian: the test is not vacuous.
  EXPECT_GT(Llin.cwiseAbs().maxCoeff(), 1e-3);
  const double area = (n - 1.0) * (n - 1.0);
  EXPECT_NEAR(mass_diagonal(V, F, MassType::Barycentric).sum(), area, 1e-9);
  EXPECT_NEAR(mass_diagonal(V, F, MassType::MixedVoronoi).sum(), area, 1e-9);
  EXPECT_GT(mass_diagonal(V, F, MassType::MixedVoronoi).minCoeff(), 0.0);
}

TEST(CotangentLaplacian, DegenerateFacesAreSkippedNotNaN) {
  MatrixX3d V(4, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 2, 0, 0;
  MatrixX3i F(2, 3);
  F << 0, 1, 2, 0, 3, 1;  // the second face is a zero-area sliver
  const Eigen::SparseMatrix<double> L = cotangent_laplacian(V, F);
  EXPECT_TRUE(Eigen::MatrixXd(L).allFinite());
  EXPECT_TRUE(mass_diagonal(V, F).allFinite());
}

TEST(BoneSegments, ChildrenAndLeafExtension) {
  const Skeleton s = cylinder_chain();
  const auto bones = bone_segments(s, bind_joint_positions(s));
  ASSERT_EQ(bones.size(), 3u);
  EXPECT_EQ(bones[0].joint, 0);
  EXPECT_EQ(bones[0].child, 1);
  EXPECT_EQ(bones[2].joint, 2);
  EXPECT_EQ(bones[2].child, -1);
  EXPECT_NEAR((bones[2].b - Eigen::Vector3d(0, 2.85, 0)).norm(), 0.0, 1e-12);  // half of the 0.9 parent bone
  EXPECT_NEAR(distance_to_segment(Eigen::Vector3d(1, 1, 0), bones[0]), 1.0, 1e-12);
  EXPECT_NEAR(distance_to_segment(Eigen::Vector3d(0, 0, 0), bones[0]), 0.6, 1e-12);
}

TEST(BoneSegments, SingleJointIsAPoint) {
  const Skeleton s = chain({{"root", -1, {1, 2, 3}}});
  const auto bones = bone_segments(s, bind_joint_positions(s));
  ASSERT_EQ(bones.size(), 1u);
  EXPECT_EQ(bones[0].a, bones[0].b);
}

TEST(SyntheticShapes, AreClosedOrientedManifolds) {
  for (const Mesh& m : {test_cylinder(), two_legs()}) {
    const TopologyReport r = analyze_topology(m.F, m.num_vertices());
    EXPECT_TRUE(r.closed());
    EXPECT_TRUE(r.manifold());
    EXPECT_TRUE(r.oriented());
    EXPECT_EQ(r.components, 1);
    EXPECT_EQ(r.genus, 0);
    EXPECT_GT(signed_volume(m.V, m.F), 0.0);
  }
}

TEST(BoneVisibility, NearestBoneBehindAWallIsSkipped) {
  const Mesh m = two_legs();
  auto occ = RayOccluder::build(m.V, m.F);
  ASSERT_TRUE(occ.ok()) << occ.error().what();
  // A: near the outer side of the left leg. B: inside the right leg, close to the gap, so the inner
  // faces of the left leg are nearer to B than to A.
  std::vector<BoneSegment> bones(2);
  bones[0] = {0, -1, {-0.75, 0.5, 0}, {-0.75, 1.5, 0}};
  bones[1] = {1, -1, {0.25, 0.5, 0}, {0.25, 1.5, 0}};
  std::vector<int> inner;
  for (int v = 0; v < m.num_vertices(); ++v)
    if (m.V(v, 0) > -0.21 && m.V(v, 0) < -0.19 && std::abs(m.V(v, 2)) < 0.05 && m.V(v, 1) > 0.6 && m.V(v, 1) < 1.4)
      inner.push_back(v);
  ASSERT_GT(inner.size(), 5u);
  const NearestVisibleBones nb = nearest_visible_bones(*occ, m.V, bones, inner);
  for (int e = 0; e < nb.size(); ++e) {
    const Eigen::Vector3d p = m.V.row(inner[e]).transpose();
    ASSERT_LT(distance_to_segment(p, bones[1]), distance_to_segment(p, bones[0]));
    EXPECT_TRUE(nb.visible[e]);
    ASSERT_EQ(nb.offsets[e + 1] - nb.offsets[e], 1);
    EXPECT_EQ(nb.bones[nb.offsets[e]], 0) << "vertex " << inner[e];
    EXPECT_NEAR(nb.distance(e), distance_to_segment(p, bones[0]), 1e-12);
  }
  // A bone outside the mesh is seen by no vertex of the body's far side: those fall back to it.
  // (Vertices on the body's bottom edge do see it: their segment leaves the mesh at once.)
  std::vector<BoneSegment> outside = {{0, -1, {0, 1.0, 3.0}, {0, 1.0, 3.0}}};
  const NearestVisibleBones all = nearest_visible_bones(*occ, m.V, outside);
  int back_facing = 0;
  for (int v = 0; v < m.num_vertices(); ++v)
    if (m.V(v, 2) < -0.35 && m.V(v, 1) > 2.15) {
      ++back_facing;
      EXPECT_FALSE(all.visible[v]);
    }
  EXPECT_GT(back_facing, 0);
  EXPECT_GE(all.fallback_count(), back_facing);
}

TEST(BoneVisibility, TiesShareTheNearestDistance) {
  const Mesh m = test_cylinder();
  auto occ = RayOccluder::build(m.V, m.F);
  ASSERT_TRUE(occ.ok());
  // Two coincident bones: every vertex is tied between them.
  std::vector<BoneSegment> bones = {{0, -1, {0, 0.5, 0}, {0, 2.5, 0}}, {1, -1, {0, 0.5, 0}, {0, 2.5, 0}}};
  const NearestVisibleBones nb = nearest_visible_bones(*occ, m.V, bones);
  for (int e = 0; e < nb.size(); ++e) EXPECT_EQ(nb.offsets[e + 1] - nb.offsets[e], 2);
  EXPECT_EQ(nb.fallback_count(), 0);
}

TEST(BoneHeat, CylinderChainFollowsTheBones) {
  const Mesh m = test_cylinder();
  const Skeleton s = cylinder_chain();
  BoneHeatStats st;
  auto W = bone_heat(m.V, m.F, s, {}, &st);
  ASSERT_TRUE(W.ok()) << W.error().what();
  expect_valid_weights(*W, m.num_vertices(), 3);
  EXPECT_EQ(st.fallback_vertices, 0);
  EXPECT_EQ(st.solves, 3);
  double mid_peak = 0, mid_peak_y = -1;
  for (int v = 0; v < m.num_vertices(); ++v) {
    const double y = m.V(v, 1);
    if (y < 0.3) EXPECT_GT(W->coeff(v, 0), 0.9) << "y = " << y;
    if (y > 2.9) EXPECT_GT(W->coeff(v, 2), 0.9) << "y = " << y;
    if (y < 0.3 || y > 2.9) EXPECT_LT(W->coeff(v, 1), 0.1) << "y = " << y;
    if (W->coeff(v, 1) > mid_peak) mid_peak = W->coeff(v, 1), mid_peak_y = y;
  }
  // The middle joint carries its bone, from itself (1.5) to its child (2.4).
  EXPECT_GT(mid_peak, 0.9);
  EXPECT_GT(mid_peak_y, 1.5);
  EXPECT_LT(mid_peak_y, 2.4);
  // Moving along the chain, weight passes from joint to joint: monotone on one side line.
  double prev0 = 2, prev2 = -1;
  for (int v = 0; v < m.num_vertices(); ++v) {
    if (std::abs(m.V(v, 2)) > 1e-12 || m.V(v, 0) < 0.149) continue;  // the x = r line, in ring order
    EXPECT_LE(W->coeff(v, 0), prev0 + 1e-9);
    EXPECT_GE(W->coeff(v, 2), prev2 - 1e-9);
    prev0 = W->coeff(v, 0);
    prev2 = W->coeff(v, 2);
  }
}

TEST(BoneHeat, LegsDoNotLeakIntoEachOther) {
  const Mesh m = two_legs();
  const Skeleton s = legs_skeleton();
  BoneHeatStats st;
  auto W = bone_heat(m.V, m.F, s, {}, &st);
  ASSERT_TRUE(W.ok()) << W.error().what();
  expect_valid_weights(*W, m.num_vertices(), s.size());
  int left = 0;
  for (int v = 0; v < m.num_vertices(); ++v) {
    // The left leg, from 0.3 below the crotch down: heat may cross the body right at the crotch.
    if (!(m.V(v, 0) < -0.05 && m.V(v, 1) < 1.7)) continue;
    ++left;
    const double right = W->coeff(v, 4) + W->coeff(v, 5) + W->coeff(v, 6);
    EXPECT_LE(right, 0.05) << "vertex " << v << " at y " << m.V(v, 1);
    const double own = W->coeff(v, 1) + W->coeff(v, 2) + W->coeff(v, 3);
    if (m.V(v, 1) < 1.4) EXPECT_GT(own, 0.9) << "vertex " << v << " at y " << m.V(v, 1);
  }
  EXPECT_GT(left, 100);
  // The feet belong most to the ankles, the top of the body to the hips.
  auto heaviest = [&](int v) {
    int best = -1;
    double w = -1;
    for (SkinWeights::InnerIterator it(*W, v); it; ++it)
      if (it.value() > w) w = it.value(), best = static_cast<int>(it.col());
    return best;
  };
  for (int v = 0; v < m.num_vertices(); ++v) {
    if (m.V(v, 1) < 1e-9) EXPECT_EQ(heaviest(v), m.V(v, 0) < 0 ? 3 : 6);
    if (m.V(v, 1) > 3 - 1e-9) EXPECT_EQ(heaviest(v), 0);
  }

  // Off-centre bones: the left leg's inner side (x = -0.2) is nearer the right leg's bones (x = 0.25)
  // than its own (x = -0.7). Only visibility keeps the right leg's heat out.
  const Skeleton off = legs_skeleton(-0.7, 0.25);
  auto Wo = bone_heat(m.V, m.F, off);
  ASSERT_TRUE(Wo.ok());
  expect_valid_weights(*Wo, m.num_vertices(), off.size());
  int nearer_right = 0;
  for (int v = 0; v < m.num_vertices(); ++v) {
    if (!(m.V(v, 0) < -0.05 && m.V(v, 1) < 1.7)) continue;
    nearer_right += m.V(v, 0) > -0.25 && m.V(v, 1) > 0.45 && m.V(v, 1) < 1.6;
    EXPECT_LE(Wo->coeff(v, 4) + Wo->coeff(v, 5) + Wo->coeff(v, 6), 0.05) << "vertex " << v << " at y " << m.V(v, 1);
  }
  EXPECT_GT(nearer_right, 10);
}

TEST(BoneHeat, BadInputIsAnError) {
  const Mesh m = capped_cylinder(0.3, 3.0, 16, 10, 2);
  auto r = bone_heat(m.V, m.F, Skeleton{}, {});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, ErrorKind::BadInput);
  MatrixX3i badF = m.F;
  badF(0, 0) = 100000;
  EXPECT_FALSE(bone_heat(m.V, badF, cylinder_chain()).ok());
  MatrixX3d badV = m.V;
  badV(3, 1) = std::nan("");
  EXPECT_FALSE(bone_heat(badV, m.F, cylinder_chain()).ok());
  EXPECT_FALSE(bone_heat(m.V, MatrixX3i(0, 3), cylinder_chain()).ok());
  Skeleton singular = cylinder_chain();
  singular.joints[1].inverse_bind.setZero();
  auto rs = bone_heat(m.V, m.F, singular);
  ASSERT_FALSE(rs.ok());
  EXPECT_NE(rs.error().message.find("middle"), std::string::npos) << rs.error().message;
  EXPECT_FALSE(RayOccluder::build(badV, m.F).ok());
  const SkinWeights wrong(3, 3);
  EXPECT_FALSE(bone_heat_local(m.V, m.F, cylinder_chain(), wrong, {0}, {0}).ok());
  auto W = bone_heat(m.V, m.F, cylinder_chain());
  ASSERT_TRUE(W.ok());
  EXPECT_FALSE(bone_heat_local(m.V, m.F, cylinder_chain(), *W, {-1}, {0}).ok());
  EXPECT_FALSE(bone_heat_local(m.V, m.F, cylinder_chain(), *W, {0}, {7}).ok());
  EXPECT_FALSE(dirty_region(m.V, m.F, cylinder_chain(), *W, {m.num_vertices()}).ok());
}

TEST(BoneHeatLocal, AllVerticesEqualsFullSolve) {
  const Mesh m = two_legs();
  const Skeleton s = legs_skeleton();
  auto full = bone_heat(m.V, m.F, s);
  ASSERT_TRUE(full.ok());
  std::vector<int> all(m.num_vertices()), joints(s.size());
  std::iota(all.begin(), all.end(), 0);
  std::iota(joints.begin(), joints.end(), 0);
  // Start from unrelated weights: with every vertex free, nothing of them may survive.
  SkinWeights junk = make_weights(m.num_vertices(), s.size(), std::vector<std::vector<Influence>>(m.num_vertices(), {{0, 1.0}}));
  auto local = bone_heat_local(m.V, m.F, s, junk, all, joints);
  ASSERT_TRUE(local.ok()) << local.error().what();
  EXPECT_LT(max_abs_difference(*local, *full), 1e-6);
}

TEST(BoneHeatLocal, OutsideIsBitIdenticalAndInsideMatchesFullSolve) {
  const Mesh m = test_cylinder();
  const Skeleton s = cylinder_chain();
  BoneHeatOptions opts;
  opts.prune_threshold = 0.0;  // so the full solution is its own exact Dirichlet boundary
  auto full = bone_heat(m.V, m.F, s, opts);
  ASSERT_TRUE(full.ok());
  std::vector<int> region;
  for (int v = 0; v < m.num_vertices(); ++v)
    if (m.V(v, 1) > 1.0 && m.V(v, 1) < 2.0) region.push_back(v);
  for (const std::vector<int>& joints : {std::vector<int>{0, 1, 2}, std::vector<int>{1}}) {
    BoneHeatStats st;
    auto local = bone_heat_local(m.V, m.F, s, *full, region, joints, opts, &st);
    ASSERT_TRUE(local.ok()) << local.error().what();
    expect_valid_weights(*local, m.num_vertices(), 3);
    EXPECT_EQ(st.unknowns, static_cast<int>(region.size()));
    EXPECT_LT(max_abs_difference(*local, *full), 1e-6);
  }

  // Now from perturbed weights: the region changes, the rest is bit-identical.
  std::vector<std::vector<Influence>> rows(m.num_vertices());
  for (int v = 0; v < m.num_vertices(); ++v) rows[v] = {{0, 0.3}, {1, 0.3}, {2, 0.4 + 1e-3 * (v % 7)}};
  SkinWeights current = make_weights(m.num_vertices(), 3, rows);
  normalize_weights(current);
  auto local = bone_heat_local(m.V, m.F, s, current, region, {0, 1, 2});
  ASSERT_TRUE(local.ok());
  expect_valid_weights(*local, m.num_vertices(), 3);
  std::vector<char> in(m.num_vertices(), 0);
  for (int v : region) in[v] = 1;
  int changed = 0;
  for (int v = 0; v < m.num_vertices(); ++v) {
    if (in[v]) {
      changed += std::abs(local->coeff(v, 1) - current.coeff(v, 1)) > 0.1;
      continue;
    }
    ASSERT_EQ(local->row(v).nonZeros(), current.row(v).nonZeros());
    for (int j = 0; j < 3; ++j) ASSERT_EQ(local->coeff(v, j), current.coeff(v, j)) << "vertex " << v;
  }
  EXPECT_GT(changed, 0);
}

TEST(DirtyRegion, FindsCorruptedBandAndLocalUpdateRepairsIt) {
  const Mesh m = test_cylinder();
  const Skeleton s = cylinder_chain();
  auto full = bone_heat(m.V, m.F, s);
  ASSERT_TRUE(full.ok());
  // Wrong weights on a band of the middle bone (y in 1.5 .. 2.4), as a merge leaves them near its seam.
  std::vector<std::vector<Influence>> rows(m.num_vertices());
  std::vector<int> band, seeds;
  for (int v = 0; v < m.num_vertices(); ++v) {
    const double y = m.V(v, 1);
    if (y > 1.85 && y < 2.15) {
      rows[v] = {{0, 1.0}};
      band.push_back(v);
      if (std::abs(y - 2.0) < 1e-9) seeds.push_back(v);
    } else {
      for (SkinWeights::InnerIterator it(*full, v); it; ++it) rows[v].push_back({static_cast<int>(it.col()), it.value()});
    }
  }
  ASSERT_FALSE(seeds.empty());
  const SkinWeights corrupted = make_weights(m.num_vertices(), 3, rows);

  auto occ = RayOccluder::build(m.V, m.F);
  ASSERT_TRUE(occ.ok());
  auto dr = dirty_region(m.V, m.F, s, corrupted, seeds, {}, {}, &*occ);
  ASSERT_TRUE(dr.ok()) << dr.error().what();
  EXPECT_EQ(dr->dirty, band);  // exactly the band: the flood stops at the clean vertices around it
  // 1 is the band's closest bone, 0 weights the band, 2 weights the ring around the region.
  EXPECT_EQ(dr->joints, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(dr->region, k_ring(m.F, m.num_vertices(), band, 2));
  EXPECT_GT(dr->region.size(), band.size());

  BoneHeatStats st;
  auto repaired = bone_heat_local(m.V, m.F, s, corrupted, dr->region, dr->joints, {}, &st, &*occ);
  ASSERT_TRUE(repaired.ok());
  expect_valid_weights(*repaired, m.num_vertices(), 3);
  EXPECT_LT(max_abs_difference(*repaired, *full), 0.02);

  // The paper's literal rule marks only the closest bone dirty: joint 0 keeps its wrong weight.
  DirtyRegionOptions literal;
  literal.include_weighted_joints = false;
  auto dl = dirty_region(m.V, m.F, s, corrupted, seeds, {}, literal, &*occ);
  ASSERT_TRUE(dl.ok());
  EXPECT_EQ(dl->dirty, band);
  EXPECT_EQ(dl->joints, (std::vector<int>{1}));

  // Clean weights: nothing is dirty, nothing to update.
  auto clean = dirty_region(m.V, m.F, s, *full, seeds, {}, {}, &*occ);
  ASSERT_TRUE(clean.ok());
  EXPECT_TRUE(clean->dirty.empty());
  EXPECT_TRUE(clean->region.empty());
}

TEST(DirtyRegion, DirtyTestUsesTheAverageOfPositiveWeights) {
  NearestVisibleBones nb;
  nb.vertices = {0, 1, 2, 3};
  nb.offsets = {0, 1, 2, 3, 4};
  nb.bones = {0, 0, 0, 0};
  nb.visible = {1, 1, 1, 1};
  nb.distance = Eigen::VectorXd::Ones(4);
  const std::vector<BoneSegment> bones = {{1, -1, {}, {}}};
  // Vertex 0: only joint 1 (clean). 1: joint 1 at 0.5 of two (clean, equal to the mean).
  // 2: joint 1 at 0.2 of three (dirty). 3: no weights (dirty).
  const SkinWeights W = make_weights(4, 3, {{{1, 1.0}}, {{0, 0.5}, {1, 0.5}}, {{0, 0.5}, {1, 0.2}, {2, 0.3}}, {}});
  EXPECT_EQ(dirty_vertices(nb, bones, W), (std::vector<char>{0, 0, 1, 1}));
}
