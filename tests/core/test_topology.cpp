// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include "chimera/core/geometry.hpp"
#include "chimera/core/topology.hpp"

#include "../shared/unit_cube.hpp"

using namespace chimera;

using test_shapes::unit_cube;

TEST(Topology, CubeIsClosedGenusZero) {
  Mesh m = unit_cube();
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
  Mesh m = unit_cube();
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
  Mesh m = unit_cube();
  std::swap(m.F(3, 1), m.F(3, 2));
  auto r = analyze_topology(m.F, m.num_vertices());
  EXPECT_FALSE(r.oriented());
  EXPECT_EQ(r.inconsistent_edges, 3);
}

TEST(Topology, WeldingSplitCornersRestoresClosedMesh) {
  // Un-indexed "flat" cube, as glTF exporters write it: 36 vertices.
  Mesh c = unit_cube(), m;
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
  Mesh a = unit_cube(), b = unit_cube();
  b.V.rowwise() += Eigen::RowVector3d(1, 1, 1);
  append_mesh(a, b);
  weld_vertices(a);  // corner (1,1,1) is now shared
  auto r = analyze_topology(a.F, a.num_vertices());
  EXPECT_EQ(r.nonmanifold_vertices, 1);
  EXPECT_FALSE(r.manifold());
  EXPECT_EQ(r.components, 1);
}

TEST(Topology, ToleranceWeldMergesNearbyPoints) {
  Mesh m = unit_cube();
  Mesh b = unit_cube();
  b.V.array() += 1e-7;
  append_mesh(m, b);
  weld_vertices(m, 1e-5);
  EXPECT_EQ(m.num_vertices(), 8);
}
