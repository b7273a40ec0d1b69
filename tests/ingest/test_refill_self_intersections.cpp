// SPDX-License-Identifier: GPL-3.0-or-later
#include <numbers>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <set>

#include "chimera/core/geometry.hpp"
#include "chimera/core/self_intersection.hpp"
#include "chimera/core/topology.hpp"
#include "chimera/ingest/make_watertight.hpp"
#include "chimera/io/load.hpp"

using namespace chimera;

namespace {


// Latitude-longitude unit sphere, outward: 2 poles (0 north, 1 south) plus rings x segments.
void sphere(MatrixX3d& V, MatrixX3i& F, int rings = 24, int segments = 48) {
  V.resize(2 + rings * segments, 3);
  V.row(0) << 0, 0, 1;
  V.row(1) << 0, 0, -1;
  for (int i = 0; i < rings; ++i) {
    const double th = std::numbers::pi * (i + 1) / (rings + 1);
    for (int j = 0; j < segments; ++j) {
      const double ph = 2 * std::numbers::pi * j / segments;
      V.row(2 + i * segments + j) << std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th);
    }
  }
  auto at = [&](int i, int j) { return 2 + i * segments + (j % segments); };
  std::vector<std::array<int, 3>> f;
  for (int j = 0; j < segments; ++j) {
    f.push_back({0, at(0, j), at(0, j + 1)});
    f.push_back({1, at(rings - 1, j + 1), at(rings - 1, j)});
  }
  for (int i = 0; i + 1 < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      f.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      f.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  F.resize(f.size(), 3);
  for (size_t i = 0; i < f.size(); ++i) F.row(i) << f[i][0], f[i][1], f[i][2];
}

// Input vertices whose exact position is still a vertex of the output.
int vertices_kept_exactly(const MatrixX3d& before, const MatrixX3d& after) {
  std::set<std::array<double, 3>> out;
  for (int i = 0; i < after.rows(); ++i) out.insert({after(i, 0), after(i, 1), after(i, 2)});
  int kept = 0;
  for (int i = 0; i < before.rows(); ++i) kept += out.count({before(i, 0), before(i, 1), before(i, 2)});
  return kept;
}

void expect_closed_genus_0_without_intersections(const MatrixX3d& V, const MatrixX3i& F) {
  std::string why;
  EXPECT_TRUE(is_watertight_solid(V, F, &why)) << why;
  const TopologyReport t = analyze_topology(F, static_cast<int>(V.rows()));
  EXPECT_EQ(t.components, 1);
  EXPECT_EQ(t.genus, 0);
  EXPECT_TRUE(self_intersecting_faces(V, F).empty());
}

}  // namespace

// The north pole pushed down through the south cap: its fan of long faces pierces the far side,
// a thin spike through the body. Both ends are cut out and refilled; the rest stays as it was.
TEST(RefillSelfIntersections, SpikeThroughTheFarSideIsCutOutAndRefilled) {
  MatrixX3d V;
  MatrixX3i F;
  sphere(V, F);
  V.row(0) << 0.02, 0.01, -1.3;
  ASSERT_FALSE(self_intersecting_faces(V, F).empty());
  const MatrixX3d V0 = V;
  RefillReport rep;
  ASSERT_TRUE(refill_self_intersections(V, F, {}, &rep));
  expect_closed_genus_0_without_intersections(V, F);
  EXPECT_EQ(rep.pairs_left, 0);
  ASSERT_FALSE(rep.clusters.empty());
  EXPECT_GT(rep.faces_removed, 0);
  EXPECT_GT(rep.faces_added, 0);
  // The spike is gone: nothing reaches below the south pole any more.
  EXPECT_GT(V.col(2).minCoeff(), -1.05);
  // Away from both poles every vertex is where it was, with the same index.
  for (int v = 2; v < V0.rows(); ++v)
    if (std::abs(V0(v, 2)) < 0.6) {
      bool found = false;
      for (int w = 0; w < V.rows() && !found; ++w) found = V.row(w) == V0.row(v);
      ASSERT_TRUE(found) << "vertex " << v << " moved";
    }
  EXPECT_EQ(rep.vertices_kept, vertices_kept_exactly(V0, V));
}

TEST(RefillSelfIntersections, SurfaceWithoutIntersectionsIsUntouched) {
  MatrixX3d V;
  MatrixX3i F;
  sphere(V, F, 8, 16);
  const MatrixX3d V0 = V;
  const MatrixX3i F0 = F;
  RefillReport rep;
  EXPECT_TRUE(refill_self_intersections(V, F, {}, &rep));
  EXPECT_TRUE(V == V0);
  EXPECT_TRUE(F == F0);
  EXPECT_TRUE(rep.clusters.empty());
}

// A cluster that no region within max_rings can mend leaves the surface as it was.
TEST(RefillSelfIntersections, FailureLeavesTheSurfaceUntouched) {
  MatrixX3d V;
  MatrixX3i F;
  sphere(V, F);
  V.row(0) << 0.02, 0.01, -1.3;
  const MatrixX3d V0 = V;
  const MatrixX3i F0 = F;
  RefillOptions opts;
  opts.max_rings = 0;
  RefillReport rep;
  EXPECT_FALSE(refill_self_intersections(V, F, opts, &rep));
  EXPECT_TRUE(V == V0);
  EXPECT_TRUE(F == F0);
  EXPECT_GT(rep.pairs_left, 0);
}

// man.off (34986 faces, closed, genus 0) intersects itself in 848 face pairs, in 15 clusters:
// fingers pressed into the palm and each other, folds at both armpits, small folds on the chest
// and the face. The ingest's options mend it locally: still the modelled surface almost
// everywhere, which a wrap or a remesh would not be.
TEST(RefillSelfIntersections, ManIsMendedLocallyByMakeWatertight) {
  const std::filesystem::path p = std::filesystem::path(CHIMERA_DATA_DIR) / "man/man.off";
  auto loaded = io::load_model(p);
  ASSERT_TRUE(loaded.ok()) << loaded.error().what();
  RiggedModel m = std::move(loaded.value());
  const MatrixX3d V0 = m.mesh.V;
  const int faces0 = m.mesh.num_faces();
  WatertightOptions opts;  // as IngestOptions sets them
  opts.keep_closed_self_intersecting = false;
  opts.max_local_repair_pairs = 2000;
  auto r = make_watertight(m, opts);
  ASSERT_TRUE(r.ok()) << r.error().what();
  std::cout << "[ report ] man/man.off: " << r->summary() << "\n";
  for (const auto& s : r->steps) std::cout << "[ report ]   " << s << "\n";
  EXPECT_GT(r->self_intersections_before, 0);
  EXPECT_EQ(r->self_intersections_after, 0);
  EXPECT_EQ(r->self_intersections_removed, r->self_intersections_before);
  EXPECT_FALSE(r->wrap_used);
  EXPECT_EQ(r->genus_after, 0);
  expect_closed_genus_0_without_intersections(m.mesh.V, m.mesh.F);
  EXPECT_NEAR(m.mesh.num_faces(), faces0, 0.2 * faces0);
  EXPECT_GE(vertices_kept_exactly(V0, m.mesh.V), 0.8 * V0.rows());
}

TEST(RefillSelfIntersections, ManClustersAreEachMended) {
  const std::filesystem::path p = std::filesystem::path(CHIMERA_DATA_DIR) / "man/man.off";
  auto loaded = io::load_model(p);
  ASSERT_TRUE(loaded.ok()) << loaded.error().what();
  MatrixX3d V = loaded->mesh.V;
  MatrixX3i F = loaded->mesh.F;
  const MatrixX3d V0 = V;
  const int genus0 = analyze_topology(F, static_cast<int>(V.rows())).genus;
  ASSERT_EQ(genus0, 0);
  RefillReport rep;
  ASSERT_TRUE(refill_self_intersections(V, F, {}, &rep));
  expect_closed_genus_0_without_intersections(V, F);
  int pairs = 0;
  for (const auto& c : rep.clusters) {
    std::cout << "[ cluster ] " << c.pairs << " pairs, " << c.faces << " faces, " << c.sides << " sides at ("
              << c.centre[0] << ", " << c.centre[1] << ", " << c.centre[2] << "): rings " << c.rings << ", "
              << c.faces_removed << " faces out, " << c.faces_added << " in\n";
    if (c.round == 0) pairs += c.pairs;
    // Each cluster was mended (rings > 0) or cut out with an earlier one (-1).
    EXPECT_NE(c.rings, 0);
  }
  EXPECT_EQ(pairs, 848);
  EXPECT_GE(rep.clusters.size(), 5u);  // several separate places, not one tangle
  EXPECT_EQ(rep.vertices_kept, vertices_kept_exactly(V0, V));
  EXPECT_GE(rep.vertices_kept, 0.9 * V0.rows());
}
