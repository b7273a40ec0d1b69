// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <map>
#include <random>

#include "chimera/core/growable_mesh.hpp"
#include "chimera/core/half_edge_map.hpp"

#include "../shared/unit_cube.hpp"

using namespace chimera;

TEST(GrowableMesh, StoresBackWhatItUnpacked) {
  Mesh m = test_shapes::unit_cube();
  m.C = Eigen::MatrixXd::Constant(m.V.rows(), 4, 0.5);
  m.FM = Eigen::VectorXi::LinSpaced(m.F.rows(), 0, static_cast<int>(m.F.rows()) - 1);
  GrowableMesh g(m);
  ASSERT_EQ(g.V.size(), static_cast<size_t>(m.V.rows()));
  ASSERT_EQ(g.F.size(), static_cast<size_t>(m.F.rows()));
  // A split appends in place; storing gives the tables back with the new rows.
  g.V.push_back(Eigen::Vector3d(9, 9, 9));
  g.C.push_back(Eigen::Vector4d(1, 0, 0, 1));
  g.F.push_back({0, 1, static_cast<int>(g.V.size()) - 1});
  g.FM.push_back(7);
  Mesh out;
  g.store(out);
  EXPECT_EQ(out.V.topRows(m.V.rows()), m.V);
  EXPECT_EQ(out.F.topRows(m.F.rows()), m.F);
  EXPECT_EQ(out.V.row(m.V.rows()), Eigen::RowVector3d(9, 9, 9));
  EXPECT_EQ(out.F.row(m.F.rows()), Eigen::RowVector3i(0, 1, static_cast<int>(m.V.rows())));
  EXPECT_EQ(out.C.rows(), m.V.rows() + 1);
  EXPECT_EQ(out.FM(m.F.rows()), 7);
  EXPECT_EQ(out.FTC.rows(), 0);  // no corner tables in, none out
}

// Against std::map under random inserts and erases (backward-shift deletion must keep every
// probe chain reachable).
TEST(HalfEdgeMap, AgreesWithAStdMapUnderRandomInsertsAndErases) {
  HalfEdgeMap h;
  std::map<std::uint64_t, int> ref;
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> vertex(0, 200), op(0, 2);
  for (int i = 0; i < 20000; ++i) {
    const std::uint64_t k = half_edge(vertex(rng), vertex(rng));
    if (op(rng) == 0) {
      h.erase(k);
      ref.erase(k);
    } else {
      h[k] = i;
      ref[k] = i;
    }
  }
  size_t n = 0;
  h.for_each([&](std::uint64_t k, int v) {
    ++n;
    ASSERT_TRUE(ref.count(k));
    EXPECT_EQ(ref.at(k), v);
  });
  EXPECT_EQ(n, ref.size());
  for (const auto& [k, v] : ref) {
    ASSERT_TRUE(h.count(k));
    EXPECT_EQ(h.at(k), v);
  }
  EXPECT_FALSE(h.count(half_edge(500, 501)));
  EXPECT_NE(half_edge(1, 2), half_edge(2, 1));
}
