// SPDX-License-Identifier: GPL-3.0-or-later
// winding_number against solid angles known in closed form.
#include <gtest/gtest.h>

#include "chimera/core/winding_number.hpp"

#include "../shared/unit_cube.hpp"

using namespace chimera;
using Eigen::Vector3d;


TEST(WindingNumber, ClosedCubeInsideOutsideAndReversed) {
  MatrixX3d V = test_shapes::unit_cube().V;
  const MatrixX3i F = test_shapes::unit_cube().F;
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
  MatrixX3d V = test_shapes::unit_cube().V;
  const MatrixX3i F = test_shapes::unit_cube().F;
  const MatrixX3i open = F.bottomRows(11);
  EXPECT_NEAR(winding_number(V, open, {0.5, 0.5, 0.5}), 11.0 / 12.0, 1e-12);
  EXPECT_NEAR(winding_number(V, MatrixX3i(0, 3), {0.5, 0.5, 0.5}), 0.0, 0.0);
}
