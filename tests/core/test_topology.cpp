// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include "chimera/core/geometry.hpp"
#include "chimera/core/topology.hpp"

using namespace chimera;

namespace {
// A unit cube as 12 triangles, outward oriented, with 8 shared vertices.
Mesh cube() {
  Mesh m;
  m.V.resize(8, 3);
  m.V << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1;
  m.F.resize(12, 3);
  m.F << 0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4, 1, 2, 6, 1, 6, 5, 2, 3, 7, 2, 7, 6, 3, 0, 4, 3, 4, 7;
  return m;
}
}  // namespace

TEST(Topology, CubeIsClosedGenusZero) {
  Mesh m = cube();
  auto r = analyze_topology(m.F, m.num_vertices());
  EXPECT_TRUE(r.closed());
  EXPECT_TRUE(r.manifold());
  EXPECT_TRUE(r.oriented());
  EXPECT_EQ(r.components, 1);
  EXPECT_EQ(r.genus, 0);
  EXPECT_EQ(r.edges, 18);
  EXPECT_NEAR(signed_volume(m.V, m.F), 1.0, 1e-12);
  EXPECT_NEAR(surface_area(m.V, m.F), 6.0, 1e-12);
  EXPECT_TRUE(volume_centroid(m.V, m.F).isApprox(Eigen::Vector3d(0.5, 0.5, 0.5)));
}

TEST(Topology, RemovingAFaceOpensOneLoop) {
  Mesh m = cube();
  m.F.conservativeResize(11, 3);
  auto r = analyze_topology(m.F, m.num_vertices());
  EXPECT_FALSE(r.closed());
  EXPECT_EQ(r.boundary_edges, 3);
  EXPECT_EQ(r.genus, -1);
  auto loops = boundary_loops(m.F, m.num_vertices());
  ASSERT_EQ(loops.size(), 1u);
  EXPECT_EQ(loops[0].size(), 3u);
}

TEST(Topology, FlippedFaceIsInconsistent) {
  Mesh m = cube();
  std::swap(m.F(3, 1), m.F(3, 2));
  auto r = analyze_topology(m.F, m.num_vertices());
  EXPECT_FALSE(r.oriented());
  EXPECT_EQ(r.inconsistent_edges, 3);
}

TEST(Topology, WeldingSplitCornersRestoresClosedMesh) {
  // Un-indexed "flat" cube, as glTF exporters write it: 36 vertices.
  Mesh c = cube(), m;
  m.V.resize(36, 3);
  m.F.resize(12, 3);
  for (int f = 0; f < 12; ++f)
    for (int k = 0; k < 3; ++k) {
      m.V.row(3 * f + k) = c.V.row(c.F(f, k));
      m.F(f, k) = 3 * f + k;
    }
  EXPECT_FALSE(analyze_topology(m.F, m.num_vertices()).closed());
  auto map = weld_vertices(m);
  EXPECT_EQ(m.num_vertices(), 8);
  EXPECT_EQ(map.size(), 36u);
  EXPECT_TRUE(analyze_topology(m.F, m.num_vertices()).closed());
}

TEST(Topology, TwoCubesSharingAVertexArePinched) {
  Mesh a = cube(), b = cube();
  b.V.rowwise() += Eigen::RowVector3d(1, 1, 1);
  append_mesh(a, b);
  weld_vertices(a);  // corner (1,1,1) is now shared
  auto r = analyze_topology(a.F, a.num_vertices());
  EXPECT_EQ(r.nonmanifold_vertices, 1);
  EXPECT_FALSE(r.manifold());
  EXPECT_EQ(r.components, 1);
}

TEST(Topology, ToleranceWeldMergesNearbyPoints) {
  Mesh m = cube();
  Mesh b = cube();
  b.V.array() += 1e-7;
  append_mesh(m, b);
  weld_vertices(m, 1e-5);
  EXPECT_EQ(m.num_vertices(), 8);
}
