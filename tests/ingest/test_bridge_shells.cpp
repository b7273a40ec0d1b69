// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include "chimera/core/geometry.hpp"
#include "chimera/core/topology.hpp"
#include "chimera/ingest/bridge_shells.hpp"

#include "../shared/unit_cube.hpp"

using namespace chimera;

namespace {

Mesh two_cubes(double gap) {
  const Mesh a = test_shapes::unit_cube();
  const double w = a.V.col(0).maxCoeff() - a.V.col(0).minCoeff();
  Mesh two;
  two.V.resize(2 * a.V.rows(), 3);
  two.V << a.V, a.V.rowwise() + Eigen::RowVector3d(w + gap, 0.013, 0.007);
  two.F.resize(2 * a.F.rows(), 3);
  two.F << a.F, a.F.array() + static_cast<int>(a.V.rows());
  return two;
}

}  // namespace

TEST(BridgeShells, APrismJoinsTwoShellsAcrossANarrowGap) {
  const Mesh m = two_cubes(0.02);
  auto r = bridge_shells(m.V, m.F, 0.05, 0.01);
  ASSERT_TRUE(r.ok()) << r.error().what();
  EXPECT_EQ(r->bridges, 1);
  ASSERT_EQ(r->gaps.size(), 1u);
  EXPECT_NEAR(r->gaps[0], 0.02, 1e-9);  // face to face
  const TopologyReport t = analyze_topology(r->F, static_cast<int>(r->V.rows()));
  EXPECT_TRUE(t.closed() && t.manifold());
  EXPECT_EQ(t.components, 1);
  // Two unit cubes and a thin prism: a little more than 2.
  const double v = signed_volume(r->V, r->F), cube = signed_volume(m.V, m.F) / 2;
  EXPECT_GT(v, 2 * cube);
  EXPECT_LT(v, 2 * cube * 1.01);
  EXPECT_NE(r->note.find("bridged 1 separate part"), std::string::npos) << r->note;
}

TEST(BridgeShells, OneShellIsLeftAloneAndAWideGapIsAnError) {
  const Mesh one = test_shapes::unit_cube();
  auto same = bridge_shells(one.V, one.F, 0.05, 0.01);
  ASSERT_TRUE(same.ok());
  EXPECT_EQ(same->bridges, 0);
  EXPECT_EQ(same->V.rows(), 0);
  const Mesh far = two_cubes(0.5);
  auto r = bridge_shells(far.V, far.F, 0.05, 0.01);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("stays 0.5 away"), std::string::npos) << r.error().message;
}
