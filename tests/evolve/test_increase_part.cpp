// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include "chimera/core/self_intersection.hpp"
#include "chimera/core/skeleton.hpp"
#include "chimera/evolve/increase_part.hpp"
#include "evolve_shapes.hpp"

using namespace chimera;
using namespace chimera::test_evolve;

TEST(IncreasePart, FourArms) {
  STICK(man, "humanoid");
  auto r = increase_part(man, "arm", 1);
  ASSERT_TRUE(r.ok()) << r.error().what();
  EXPECT_EQ(r->tool, "increase");
  expect_valid(r->model);
  EXPECT_TRUE(self_intersecting_faces(r->model.mesh.V, r->model.mesh.F, 1).empty());
  EXPECT_EQ(count_family(r->model, "arm"), 4);
  // Mirrored as a pair: one more arm.L and one more arm.R.
  int left = 0, right = 0;
  for (const Part& p : r->model.meta.parts) {
    left += p.label == "arm.L";
    right += p.label == "arm.R";
  }
  EXPECT_EQ(left, 2);
  EXPECT_EQ(right, 2);
  const double s = symmetry_residual(r->model.mesh.V), s0 = symmetry_residual(man.mesh.V);
  std::printf("four arms: symmetry residual %.4f (input %.4f)\n", s, s0);
  EXPECT_LT(s, 2 * s0 + 0.005);
}

TEST(IncreasePart, CopiesAreSpaced) {
  STICK(quad, "quadruped");
  IncreaseOptions inc;
  auto r = increase_part(quad, "foreleg", 1, {}, inc);
  ASSERT_TRUE(r.ok()) << r.error().what();
  expect_valid(r->model);
  EXPECT_EQ(count_family(r->model, "foreleg"), 4);
  // The roots of the two left forelegs are apart by more than one leg loop diameter.
  const auto G = rest_global_transforms(r->model.skeleton);
  std::vector<Eigen::Vector3d> roots;
  for (const Part& p : r->model.meta.parts)
    if (p.label == "foreleg.L" && !p.joints.empty()) roots.push_back(G[p.joints[0]].block<3, 1>(0, 3));
  ASSERT_EQ(roots.size(), 2u);
  EXPECT_GT((roots[0] - roots[1]).norm(), 0.05);
}

TEST(IncreasePart, BadCountsAndLabels) {
  STICK(man, "humanoid");
  EXPECT_FALSE(increase_part(man, "arm", 0).ok());
  EXPECT_FALSE(increase_part(man, "arm", 3).ok());
  auto r = increase_part(man, "tail", 1);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, ErrorKind::BadInput);
}
