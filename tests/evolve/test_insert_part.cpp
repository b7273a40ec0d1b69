// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include "chimera/core/skeleton.hpp"
#include "chimera/evolve/insert_part.hpp"
#include "evolve_shapes.hpp"

using namespace chimera;
using namespace chimera::test_evolve;

TEST(InsertPart, TailOnHumanoid) {
  STICK(man, "humanoid");
  STICK(quad, "quadruped");
  ASSERT_EQ(count_family(man, "tail"), 0);
  const int at = insert_joint(man, "tail");
  ASSERT_GE(at, 0);
  EXPECT_EQ(man.skeleton.joints[at].label, "hips");
  auto r = insert_part(man, quad, "tail");
  ASSERT_TRUE(r.ok()) << r.error().what();
  EXPECT_EQ(r->tool, "insert");
  expect_valid(r->model);
  EXPECT_EQ(count_family(r->model, "tail"), 1);
  EXPECT_EQ(count_family(r->model, "arm"), 2);
  EXPECT_GT(r->model.skeleton.size(), man.skeleton.size());
  // The tail hangs behind (-Z) the hips.
  const auto G = rest_global_transforms(r->model.skeleton);
  double min_z = 1e9;
  for (int j = 0; j < r->model.skeleton.size(); ++j)
    if (r->model.skeleton.joints[j].label == "tail") min_z = std::min(min_z, G[j](2, 3));
  EXPECT_LT(min_z, G[at](2, 3));
  const double s = symmetry_residual(r->model.mesh.V);
  std::printf("humanoid with a tail: symmetry residual %.4f (input %.4f)\n", s, symmetry_residual(man.mesh.V));
  EXPECT_LT(s, 0.02);
}

TEST(InsertPart, RefusesWhatTheShapeHas) {
  STICK(man, "humanoid");
  STICK(quad, "quadruped");
  auto r = insert_part(quad, quad, "tail");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("already"), std::string::npos);
  EXPECT_FALSE(insert_part(man, quad, "wing").ok());  // the donor has none
}
