// SPDX-License-Identifier: GPL-3.0-or-later
// winding_number against solid angles known in closed form.
#include <gtest/gtest.h>

#include "chimera/core/winding_number.hpp"

using namespace chimera;
using Eigen::Vector3d;

namespace {
void unit_cube(MatrixX3d& V, MatrixX3i& F) {
  V.resize(8, 3);
  V << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1;
  F.resize(12, 3);
  F << 0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4, 1, 2, 6, 1, 6, 5, 2, 3, 7, 2, 7, 6, 3, 0, 4, 3, 4, 7;
}
}  // namespace

TEST(WindingNumber, ClosedCubeInsideOutsideAndReversed) {
  MatrixX3d V;
  MatrixX3i F;
  unit_cube(V, F);
  EXPECT_NEAR(winding_number(V, F, {0.5, 0.5, 0.5}), 1.0, 1e-12);
  EXPECT_NEAR(winding_number(V, F, {0.01, 0.9, 0.2}), 1.0, 1e-12);
  EXPECT_NEAR(winding_number(V, F, {1.5, 0.5, 0.5}), 0.0, 1e-12);
  EXPECT_NEAR(winding_number(V, F, {-3, 7, 2}), 0.0, 1e-12);
  MatrixX3i R = F;
  R.col(1).swap(R.col(2));
  EXPECT_NEAR(winding_number(V, R, {0.5, 0.5, 0.5}), -1.0, 1e-12);
}

TEST(WindingNumber, OpenCubeFromItsCentre) {
  // Seen from the centre each of the six sides subtends 4 pi / 6, each of its two triangles half
  // of that (the diagonal cuts the square symmetrically about the centre's foot): without one
  // triangle the winding number is 11/12.
  MatrixX3d V;
  MatrixX3i F;
  unit_cube(V, F);
  const MatrixX3i open = F.bottomRows(11);
  EXPECT_NEAR(winding_number(V, open, {0.5, 0.5, 0.5}), 11.0 / 12.0, 1e-12);
  EXPECT_NEAR(winding_number(V, MatrixX3i(0, 3), {0.5, 0.5, 0.5}), 0.0, 0.0);
}
