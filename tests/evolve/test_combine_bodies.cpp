// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include "chimera/core/geometry.hpp"
#include "chimera/evolve/combine_bodies.hpp"
#include "evolve_shapes.hpp"

using namespace chimera;
using namespace chimera::test_evolve;

TEST(CombineBodies, Centaur) {
  STICK(quad, "quadruped");
  STICK(man, "humanoid");
  auto r = combine_bodies(quad, man);
  ASSERT_TRUE(r.ok()) << r.error().what();
  EXPECT_EQ(r->tool, "combine");
  expect_valid(r->model);
  // A centaur: four legs of the quadruped, the humanoid's arms and head, no quadruped neck.
  EXPECT_EQ(count_family(r->model, "foreleg"), 2);
  EXPECT_EQ(count_family(r->model, "hindleg"), 2);
  EXPECT_EQ(count_family(r->model, "arm"), 2);
  EXPECT_EQ(count_family(r->model, "head"), 1);
  EXPECT_EQ(count_family(r->model, "leg"), 0);
  // The upper body stands up from the back: taller than the quadruped was.
  EXPECT_GT(bounding_box(r->model.mesh.V).size().y(), bounding_box(quad.mesh.V).size().y());
  const double s = symmetry_residual(r->model.mesh.V);
  std::printf("centaur symmetry residual %.4f (inputs %.4f, %.4f)\n", s, symmetry_residual(quad.mesh.V),
              symmetry_residual(man.mesh.V));
  EXPECT_LT(s, 0.02);
}

TEST(CombineBodies, NeedsHumanoidOnTop) {
  STICK(quad, "quadruped");
  STICK(man, "humanoid");
  auto r = combine_bodies(man, quad);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, ErrorKind::BadInput);
  EXPECT_FALSE(combine_bodies(quad, quad).ok());
}
