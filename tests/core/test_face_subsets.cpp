// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include "chimera/core/face_subsets.hpp"
#include "chimera/core/geometry.hpp"

#include "../shared/unit_cube.hpp"

using namespace chimera;

TEST(FaceSubsets, TwoCubesSplitIntoTheirComponentsAndCompactCopies) {
  const Mesh a = test_shapes::unit_cube();
  Mesh two;
  two.V.resize(2 * a.V.rows(), 3);
  two.V << a.V, a.V.rowwise() + Eigen::RowVector3d(3, 0, 0);
  two.F.resize(2 * a.F.rows(), 3);
  two.F << a.F, a.F.array() + static_cast<int>(a.V.rows());
  const auto comps = component_faces(two.F, static_cast<int>(two.V.rows()));
  ASSERT_EQ(comps.size(), 2u);
  for (const auto& c : comps) EXPECT_EQ(c.size(), static_cast<size_t>(a.F.rows()));
  // The second cube, compact: its own 8 vertices, the same volume, renumbered from 0.
  const FaceSubset s = compact_faces(two.V, two.F, comps[1]);
  EXPECT_EQ(s.V.rows(), a.V.rows());
  EXPECT_EQ(s.F.maxCoeff(), a.V.rows() - 1);
  EXPECT_NEAR(signed_volume(s.V, s.F), signed_volume(a.V, a.F), 1e-12);
  EXPECT_NEAR(s.V.col(0).minCoeff(), a.V.col(0).minCoeff() + 3, 1e-12);
  // select_faces keeps the rows asked for, in that order, on the same vertices.
  const MatrixX3i sel = select_faces(two.F, {13, 2});
  EXPECT_EQ(sel.row(0), two.F.row(13));
  EXPECT_EQ(sel.row(1), two.F.row(2));
  EXPECT_TRUE(component_faces(MatrixX3i(0, 3), 0).empty());
}
