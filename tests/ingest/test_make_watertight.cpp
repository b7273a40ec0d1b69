// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "chimera/core/geometry.hpp"
#include "chimera/core/self_intersection.hpp"
#include "chimera/core/topology.hpp"
#include "chimera/ingest/make_watertight.hpp"
#include "chimera/ingest/transfer_weights.hpp"
#include "chimera/io/load.hpp"

#include "../shared/unit_cube.hpp"

using namespace chimera;

namespace {

constexpr double kPi = 3.14159265358979323846;

using test_shapes::unit_cube;

// Latitude-longitude sphere, outward, closed: 2 poles plus (rings x segments) vertices.
Mesh sphere(const Eigen::Vector3d& c, double r, int rings = 24, int segments = 48) {
  Mesh m;
  m.V.resize(2 + rings * segments, 3);
  m.V.row(0) = (c + Eigen::Vector3d(0, 0, r)).transpose();
  m.V.row(1) = (c - Eigen::Vector3d(0, 0, r)).transpose();
  for (int i = 0; i < rings; ++i) {
    const double th = kPi * (i + 1) / (rings + 1);
    for (int j = 0; j < segments; ++j) {
      const double ph = 2 * kPi * j / segments;
      m.V.row(2 + i * segments + j) =
          (c + r * Eigen::Vector3d(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th))).transpose();
    }
  }
  auto at = [&](int i, int j) { return 2 + i * segments + (j % segments); };
  std::vector<Eigen::Vector3i> f;
  for (int j = 0; j < segments; ++j) {
    f.emplace_back(0, at(0, j), at(0, j + 1));
    f.emplace_back(1, at(rings - 1, j + 1), at(rings - 1, j));
  }
  for (int i = 0; i + 1 < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      f.emplace_back(at(i, j), at(i + 1, j), at(i + 1, j + 1));
      f.emplace_back(at(i, j), at(i + 1, j + 1), at(i, j + 1));
    }
  m.F.resize(f.size(), 3);
  for (size_t i = 0; i < f.size(); ++i) m.F.row(i) = f[i].transpose();
  return m;
}

// A model with two joints whose weights vary smoothly with x (so interpolation is checkable).
RiggedModel rig(Mesh mesh) {
  RiggedModel m;
  m.mesh = std::move(mesh);
  Joint a, b;
  a.name = "root";
  b.name = "tip";
  b.parent = 0;
  m.skeleton.joints = {a, b};
  const Box box = bounding_box(m.mesh.V);
  std::vector<std::vector<Influence>> inf(m.mesh.num_vertices());
  for (int v = 0; v < m.mesh.num_vertices(); ++v) {
    const double t = (m.mesh.V(v, 0) - box.min.x()) / std::max(1e-12, box.size().x());
    inf[v] = {{0, 1.0 - t}, {1, t}};
  }
  m.weights = make_weights(m.mesh.num_vertices(), 2, inf);
  return m;
}

void expect_solid(const RiggedModel& m) {
  const TopologyReport t = analyze_topology(m.mesh.F, m.mesh.num_vertices());
  EXPECT_TRUE(t.closed());
  EXPECT_TRUE(t.manifold());
  EXPECT_TRUE(t.oriented());
  EXPECT_EQ(t.components, 1);
  EXPECT_GT(signed_volume(m.mesh.V, m.mesh.F), 0.0);
  EXPECT_TRUE(self_intersecting_faces(m.mesh.V, m.mesh.F, 1).empty());
  EXPECT_EQ(validate_mesh(m.mesh), "");
  if (m.rigged()) {
    ASSERT_EQ(m.weights.rows(), m.mesh.V.rows());
    EXPECT_EQ(validate_weights(m.weights, 1e-9), "");
    // Every vertex, referenced or not, carries a full weight.
    for (int v = 0; v < m.weights.outerSize(); ++v) {
      double s = 0;
      for (SkinWeights::InnerIterator it(m.weights, v); it; ++it) s += it.value();
      ASSERT_NEAR(s, 1.0, 1e-9) << "vertex " << v;
    }
  }
  EXPECT_EQ(validate_model(m), "");
}

}  // namespace

// ---- closest-point transfer ----

TEST(TransferWeights, ClosestPointMatchesBruteForce) {
  const Mesh s = sphere(Eigen::Vector3d(0.2, -0.1, 0.3), 1.3, 10, 20);
  const ClosestPointIndex index(s.V, s.F);
  // One single-face index per triangle: the brute force answer, without the tree.
  std::vector<ClosestPointIndex> single;
  for (int f = 0; f < s.F.rows(); ++f) single.emplace_back(s.V, MatrixX3i(s.F.row(f)));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-3, 3);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    double best = 1e300;
    for (const auto& one : single) best = std::min(best, one.closest(p).squared_distance);
    const auto h = index.closest(p);
    ASSERT_NEAR(h.squared_distance, best, 1e-12);
    EXPECT_NEAR(h.barycentric.sum(), 1.0, 1e-12);
    EXPECT_GE(h.barycentric.minCoeff(), 0.0);
    const Eigen::Vector3d q = h.barycentric[0] * s.V.row(s.F(h.face, 0)).transpose() +
                              h.barycentric[1] * s.V.row(s.F(h.face, 1)).transpose() +
                              h.barycentric[2] * s.V.row(s.F(h.face, 2)).transpose();
    EXPECT_LT((q - h.point).norm(), 1e-12);
    EXPECT_NEAR((q - p).squaredNorm(), h.squared_distance, 1e-12);
    // No vertex is closer than the closest point.
    for (int v = 0; v < s.V.rows(); ++v) ASSERT_GE((s.V.row(v).transpose() - p).squaredNorm(), best - 1e-12);
  }
}

TEST(TransferWeights, ClosestPointOnOneTriangle) {
  MatrixX3d V(3, 3);
  V << 0, 0, 0, 2, 0, 0, 0, 2, 0;
  MatrixX3i F(1, 3);
  F << 0, 1, 2;
  const ClosestPointIndex t(V, F);
  auto h = t.closest(Eigen::Vector3d(0.5, 0.5, 3));  // above the interior: straight down
  EXPECT_NEAR(h.squared_distance, 9.0, 1e-12);
  EXPECT_LT((h.barycentric - Eigen::Vector3d(0.5, 0.25, 0.25)).norm(), 1e-12);
  h = t.closest(Eigen::Vector3d(-1, -1, 0));  // beyond a corner: the corner
  EXPECT_LT((h.barycentric - Eigen::Vector3d(1, 0, 0)).norm(), 1e-12);
  h = t.closest(Eigen::Vector3d(1, -1, 0));  // beyond an edge: its midpoint
  EXPECT_LT((h.point - Eigen::Vector3d(1, 0, 0)).norm(), 1e-12);
  h = t.closest(Eigen::Vector3d(2, 2, 0));  // beyond the hypotenuse
  EXPECT_LT((h.point - Eigen::Vector3d(1, 1, 0)).norm(), 1e-12);
}

TEST(TransferWeights, InterpolatesExactlyAtVerticesAndOnFaces) {
  RiggedModel m = rig(sphere(Eigen::Vector3d::Zero(), 1.0, 8, 16));
  // At the source vertices themselves the weights come back unchanged.
  const SkinWeights same = transfer_weights(m.mesh.V, m.mesh.F, m.weights, m.mesh.V);
  EXPECT_EQ(validate_weights(same, 1e-12), "");
  EXPECT_LT((Eigen::MatrixXd(same) - Eigen::MatrixXd(m.weights)).cwiseAbs().maxCoeff(), 1e-12);
  // At face centroids pushed slightly outwards: the average of the corners.
  MatrixX3d P(m.mesh.F.rows(), 3);
  for (int f = 0; f < m.mesh.F.rows(); ++f) {
    const Eigen::RowVector3d c = (m.mesh.V.row(m.mesh.F(f, 0)) + m.mesh.V.row(m.mesh.F(f, 1)) +
                                  m.mesh.V.row(m.mesh.F(f, 2))) / 3.0;
    const Eigen::RowVector3d n = face_normals(m.mesh.V, m.mesh.F).row(f);
    P.row(f) = c + 1e-3 * n;
  }
  const SkinWeights w = transfer_weights(m.mesh.V, m.mesh.F, m.weights, P);
  EXPECT_EQ(validate_weights(w, 1e-12), "");
  const Eigen::MatrixXd W = m.weights, Wd = w;
  for (int f = 0; f < m.mesh.F.rows(); ++f) {
    const Eigen::RowVectorXd expect =
        (W.row(m.mesh.F(f, 0)) + W.row(m.mesh.F(f, 1)) + W.row(m.mesh.F(f, 2))) / 3.0;
    ASSERT_LT((Wd.row(f) - expect).cwiseAbs().maxCoeff(), 1e-9) << "face " << f;
  }
}

// ---- make_watertight on synthetic shapes ----

TEST(MakeWatertight, WatertightInputIsUnchanged) {
  RiggedModel m = rig(sphere(Eigen::Vector3d(1, 2, 3), 0.7));
  const RiggedModel before = m;
  auto r = make_watertight(m);
  ASSERT_TRUE(r.ok()) << r.error().what();
  EXPECT_TRUE(r->already_watertight);
  EXPECT_FALSE(r->orientation_fixed);
  EXPECT_TRUE(m.mesh.V == before.mesh.V);
  EXPECT_TRUE(m.mesh.F == before.mesh.F);
  EXPECT_EQ((Eigen::MatrixXd(m.weights) - Eigen::MatrixXd(before.weights)).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(r->faces_before, r->faces_after);
  expect_solid(m);
}

TEST(MakeWatertight, InsideOutInputIsFlippedOnly) {
  RiggedModel m = rig(sphere(Eigen::Vector3d::Zero(), 1.0));
  m.mesh.F.col(1).swap(m.mesh.F.col(2));
  const MatrixX3d V = m.mesh.V;
  auto r = make_watertight(m);
  ASSERT_TRUE(r.ok()) << r.error().what();
  EXPECT_TRUE(r->already_watertight);
  EXPECT_TRUE(r->orientation_fixed);
  EXPECT_TRUE(m.mesh.V == V);
  expect_solid(m);
}

TEST(MakeWatertight, CubeWithOneFaceRemovedIsFilled) {
  Mesh cube = unit_cube();
  // Drop the top square (two triangles, z = 1): a 4-edge hole.
  MatrixX3i F(10, 3);
  int k = 0;
  for (int f = 0; f < 12; ++f)
    if (f != 2 && f != 3) F.row(k++) = cube.F.row(f);
  cube.F = F;
  RiggedModel m = rig(cube);
  const RiggedModel before = m;
  auto r = make_watertight(m);
  ASSERT_TRUE(r.ok()) << r.error().what();
  EXPECT_FALSE(r->already_watertight);
  EXPECT_EQ(r->boundary_edges_before, 4);
  EXPECT_EQ(r->holes_filled, 1);
  EXPECT_FALSE(r->wrap_used);
  EXPECT_FALSE(r->union_used);
  expect_solid(m);
  EXPECT_NEAR(signed_volume(m.mesh.V, m.mesh.F), 1.0, 1e-6);
  EXPECT_NEAR(surface_area(m.mesh.V, m.mesh.F), 6.0, 1e-6);
  // The original corners keep their exact weights.
  const Eigen::MatrixXd W0 = before.weights, W = m.weights;
  for (int v = 0; v < m.mesh.num_vertices(); ++v)
    for (int u = 0; u < before.mesh.num_vertices(); ++u)
      if ((m.mesh.V.row(v) - before.mesh.V.row(u)).norm() == 0.0)
        EXPECT_LT((W.row(v) - W0.row(u)).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_FALSE(r->steps.empty());
  EXPECT_NE(r->summary().find("filled 1 hole"), std::string::npos) << r->summary();
}

TEST(MakeWatertight, OverlappingSpheresAreUnited) {
  Mesh a = sphere(Eigen::Vector3d::Zero(), 1.0), b = sphere(Eigen::Vector3d(1, 0, 0), 1.0);
  const double va = signed_volume(a.V, a.F), vb = signed_volume(b.V, b.F);
  append_mesh(a, b);
  RiggedModel m = rig(a);
  auto r = make_watertight(m);
  ASSERT_TRUE(r.ok()) << r.error().what();
  EXPECT_EQ(r->components_before, 2);
  EXPECT_TRUE(r->union_used) << r->fallback_reason;
  EXPECT_FALSE(r->wrap_used);
  expect_solid(m);
  const double v = signed_volume(m.mesh.V, m.mesh.F);
  // Exact spheres: 2 * 4/3 pi minus the lens pi (4r + d)(2r - d)^2 / 12 = 5 pi / 12.
  EXPECT_LT(v, va + vb - 1.0);
  EXPECT_GT(v, std::max(va, vb));
  EXPECT_NEAR(v, 8.0 * kPi / 3.0 - 5.0 * kPi / 12.0, 0.1);
}

TEST(MakeWatertight, TinySpeckIsRemoved) {
  Mesh a = sphere(Eigen::Vector3d::Zero(), 1.0);
  Mesh speck = unit_cube();
  speck.V = (speck.V.array() * 0.01).matrix();
  speck.V.col(0).array() += 3.0;
  append_mesh(a, speck);
  RiggedModel m = rig(a);
  auto r = make_watertight(m);
  ASSERT_TRUE(r.ok()) << r.error().what();
  EXPECT_EQ(r->components_before, 2);
  EXPECT_EQ(r->components_removed, 1);
  EXPECT_FALSE(r->wrap_used);
  EXPECT_FALSE(r->union_used);
  expect_solid(m);
  EXPECT_LT(bounding_box(m.mesh.V).max.x(), 1.0 + 1e-9);
}

TEST(MakeWatertight, ForcedWrapGivesASolidNearTheInput) {
  Mesh a = sphere(Eigen::Vector3d::Zero(), 1.0), b = sphere(Eigen::Vector3d(0.8, 0, 0), 1.0);
  append_mesh(a, b);
  RiggedModel m = rig(a);
  WatertightOptions o;
  o.force_wrap = true;
  auto r = make_watertight(m, o);
  ASSERT_TRUE(r.ok()) << r.error().what();
  EXPECT_TRUE(r->wrap_used);
  EXPECT_GT(r->wrap_alpha, 0.0);
  expect_solid(m);
  // The wrap stays within a few offsets of the input's outer surface.
  EXPECT_LT(r->max_weight_transfer_distance, 0.05);
  const double exact = 2 * 4.0 * kPi / 3.0 - kPi * (4 + 0.8) * 1.2 * 1.2 / 12.0;
  EXPECT_NEAR(signed_volume(m.mesh.V, m.mesh.F), exact, 0.05 * exact);
}

TEST(MakeWatertight, PartsWithANarrowGapAreBridged) {
  // Two closed spheres 0.02 apart (0.4% of the diagonal): no union can join them.
  Mesh a = sphere(Eigen::Vector3d::Zero(), 1.0), b = sphere(Eigen::Vector3d(2.02, 0.013, 0.007), 1.0);
  append_mesh(a, b);
  RiggedModel m = rig(a);
  auto r = make_watertight(m);
  ASSERT_TRUE(r.ok()) << r.error().what();
  EXPECT_EQ(r->bridges, 1) << r->fallback_reason;
  EXPECT_FALSE(r->wrap_used);
  expect_solid(m);
  // A thin bridge adds little to the two balls.
  const double two = 2 * signed_volume(sphere(Eigen::Vector3d::Zero(), 1.0).V, sphere(Eigen::Vector3d::Zero(), 1.0).F);
  EXPECT_GT(signed_volume(m.mesh.V, m.mesh.F), two);
  EXPECT_LT(signed_volume(m.mesh.V, m.mesh.F), two * 1.01);
}

TEST(MakeWatertight, PartsFarApartAreWrapped) {
  Mesh a = sphere(Eigen::Vector3d::Zero(), 1.0), b = sphere(Eigen::Vector3d(2.3, 0, 0), 1.0);
  append_mesh(a, b);
  RiggedModel m = rig(a);
  auto r = make_watertight(m);
  ASSERT_TRUE(r.ok()) << r.error().what();
  EXPECT_TRUE(r->wrap_used);
  EXPECT_FALSE(r->fallback_reason.empty());
  expect_solid(m);
}

TEST(MakeWatertight, UvsAreCarriedOver) {
  Mesh cube = unit_cube();
  cube.TC.resize(8, 2);
  for (int v = 0; v < 8; ++v) cube.TC.row(v) << cube.V(v, 0), cube.V(v, 1);
  cube.FTC = cube.F;
  MatrixX3i F(10, 3), FTC(10, 3);
  int k = 0;
  for (int f = 0; f < 12; ++f)
    if (f != 2 && f != 3) {
      F.row(k) = cube.F.row(f);
      FTC.row(k++) = cube.FTC.row(f);
    }
  cube.F = F;
  cube.FTC = FTC;
  RiggedModel m = rig(cube);
  auto r = make_watertight(m);
  ASSERT_TRUE(r.ok()) << r.error().what();
  ASSERT_TRUE(m.mesh.has_uv());
  EXPECT_EQ(validate_mesh(m.mesh), "");
  // UV = (x, y) everywhere on the input, so interpolation must reproduce it at every corner.
  for (int f = 0; f < m.mesh.F.rows(); ++f)
    for (int c = 0; c < 3; ++c) {
      const int v = m.mesh.F(f, c), t = m.mesh.FTC(f, c);
      EXPECT_NEAR(m.mesh.TC(t, 0), m.mesh.V(v, 0), 1e-9);
      EXPECT_NEAR(m.mesh.TC(t, 1), m.mesh.V(v, 1), 1e-9);
    }
}

TEST(MakeWatertight, BadInputIsAnErrorAndLeavesTheModel) {
  RiggedModel empty;
  auto r = make_watertight(empty);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, ErrorKind::BadInput);

  // A flat sheet has no inside to repair towards.
  Mesh sheet;
  sheet.V.resize(4, 3);
  sheet.V << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0;
  sheet.F.resize(2, 3);
  sheet.F << 0, 1, 2, 0, 2, 3;
  RiggedModel flat = rig(sheet);
  const RiggedModel before = flat;
  auto f = make_watertight(flat);
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.error().kind, ErrorKind::BadInput);
  EXPECT_NE(f.error().message.find("volume"), std::string::npos) << f.error().message;
  EXPECT_TRUE(flat.mesh.V == before.mesh.V);
  EXPECT_TRUE(flat.mesh.F == before.mesh.F);

  RiggedModel nan = rig(sphere(Eigen::Vector3d::Zero(), 1.0, 4, 8));
  nan.mesh.V(3, 1) = std::nan("");
  EXPECT_FALSE(make_watertight(nan).ok());
}

// ---- the bundled characters ----

namespace {

// Loads a bundled character; an empty result means its reader is missing from the build, which
// the tests treat as a failure (every bundled format has its reader).
std::optional<RiggedModel> load_bundled(const std::string& rel) {
  const std::filesystem::path p = std::filesystem::path(CHIMERA_DATA_DIR) / rel;
  auto r = io::load_model(p);
  if (!r.ok() && r.error().message.find("not available in this build") != std::string::npos) return std::nullopt;
  EXPECT_TRUE(r.ok()) << r.error().what();
  if (!r.ok()) return RiggedModel{};
  return std::move(r.value());
}

}  // namespace

class BundledOpen : public ::testing::TestWithParam<const char*> {};

TEST_P(BundledOpen, BecomesOneClosedSolidWithNormalizedWeights) {
  auto m = load_bundled(GetParam());
  ASSERT_TRUE(m) << GetParam() << ": could not be loaded (its reader is part of every build)";
  ASSERT_GT(m->mesh.num_faces(), 0);
  const int joints = m->skeleton.size();
  auto r = make_watertight(*m);
  ASSERT_TRUE(r.ok()) << r.error().what();
  std::cout << "[ report ] " << GetParam() << ": " << r->summary() << "\n";
  for (const auto& s : r->steps) std::cout << "[ report ]   " << s << "\n";
  EXPECT_FALSE(r->already_watertight);
  EXPECT_GT(r->components_before, 1);
  EXPECT_GT(r->boundary_edges_before, 0);
  expect_solid(*m);
  EXPECT_EQ(m->skeleton.size(), joints);
  EXPECT_TRUE(m->rigged());
  EXPECT_LT(r->seconds, 60.0);  // not a timing assertion: a hang guard
}

INSTANTIATE_TEST_SUITE_P(Characters, BundledOpen,
                         ::testing::Values("snoutx10k/snoutx10k.iqm", "frankie/Frankie.iqm"));

class BundledWatertight : public ::testing::TestWithParam<const char*> {};

TEST_P(BundledWatertight, PassesThroughUnchanged) {
  auto m = load_bundled(GetParam());
  ASSERT_TRUE(m) << GetParam() << ": could not be loaded (its reader is part of every build)";
  const MatrixX3d V = m->mesh.V;
  const MatrixX3i F = m->mesh.F;
  auto r = make_watertight(*m);
  ASSERT_TRUE(r.ok()) << r.error().what();
  std::cout << "[ report ] " << GetParam() << ": " << r->summary() << "\n";
  EXPECT_TRUE(r->already_watertight);
  EXPECT_FALSE(r->orientation_fixed);
  EXPECT_TRUE(m->mesh.V == V);
  EXPECT_TRUE(m->mesh.F == F);
  expect_solid(*m);
}

INSTANTIATE_TEST_SUITE_P(Characters, BundledWatertight, ::testing::Values("fox/Fox.glb", "elephant/elephant.off"));

// man.off is closed but intersects itself in 848 face pairs (fingers in the palm and each other,
// folds at the armpits), more than the default max_local_repair_pairs: it is kept exactly as
// modelled, and the report says so (the ingest's options mend it: test_refill_self_intersections).
TEST(BundledCharacters, ManIsKeptAsModelledWithItsSelfIntersectionsReported) {
  auto m = load_bundled("man/man.off");
  ASSERT_TRUE(m) << "man.off: could not be loaded (its reader is part of every build)";
  const MatrixX3d V = m->mesh.V;
  const MatrixX3i F = m->mesh.F;
  auto r = make_watertight(*m);
  ASSERT_TRUE(r.ok()) << r.error().what();
  std::cout << "[ report ] man/man.off: " << r->summary() << "\n";
  EXPECT_TRUE(r->already_watertight);
  EXPECT_GT(r->self_intersections_before, 0);
  EXPECT_EQ(r->self_intersections_after, r->self_intersections_before);
  EXPECT_TRUE(m->mesh.V == V);
  EXPECT_TRUE(m->mesh.F == F);
  const TopologyReport t = analyze_topology(m->mesh.F, m->mesh.num_vertices());
  EXPECT_TRUE(t.closed() && t.manifold() && t.oriented());
  EXPECT_EQ(t.components, 1);
  EXPECT_GT(signed_volume(m->mesh.V, m->mesh.F), 0.0);
}

// Every bundled character comes out closed, manifold, outward and in one piece; without
// self-intersections unless it was a closed input kept as modelled (reported).
class BundledAll : public ::testing::TestWithParam<const char*> {};

TEST_P(BundledAll, ComesOutAsOneClosedSolid) {
  auto m = load_bundled(GetParam());
  ASSERT_TRUE(m) << GetParam() << ": could not be loaded (its reader is part of every build)";
  auto r = make_watertight(*m);
  ASSERT_TRUE(r.ok()) << r.error().what();
  std::cout << "[ report ] " << GetParam() << ": " << r->summary() << " (self-intersecting pairs before "
            << r->self_intersections_before << ", after " << r->self_intersections_after << ")\n";
  if (r->self_intersections_after == 0) {
    expect_solid(*m);
  } else {
    EXPECT_TRUE(r->already_watertight);
    EXPECT_EQ(validate_model(*m), "");
  }
  const TopologyReport t = analyze_topology(m->mesh.F, m->mesh.num_vertices());
  EXPECT_TRUE(t.closed() && t.manifold() && t.oriented());
  EXPECT_EQ(t.components, 1);
}

INSTANTIATE_TEST_SUITE_P(Characters, BundledAll,
                         ::testing::Values("fox/Fox.glb", "cesium_man/CesiumMan.glb", "rigged_figure/RiggedFigure.glb",
                                           "snoutx10k/snoutx10k.iqm", "frankie/Frankie.iqm", "man/man.off",
                                           "armadillo/armadillo.off", "camel/camel.off", "elephant/elephant.off",
                                           "dino/dino.off"));
