// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include "chimera/core/self_intersection.hpp"
#include "chimera/evolve/replace_part.hpp"
#include "evolve_shapes.hpp"

using namespace chimera;
using namespace chimera::test_evolve;

TEST(ReplacePart, HumanoidHeadOntoQuadruped) {
  STICK(quad, "quadruped");
  STICK(man, "humanoid");
  ASSERT_EQ(count_family(quad, "head"), 1) << part_labels(quad.meta);
  auto r = replace_part(quad, man, "head");
  ASSERT_TRUE(r.ok()) << r.error().what();
  EXPECT_EQ(r->tool, "replace");
  expect_valid(r->model);
  EXPECT_TRUE(self_intersecting_faces(r->model.mesh.V, r->model.mesh.F, 1).empty());
  EXPECT_EQ(count_family(r->model, "head"), 1);
  EXPECT_EQ(count_family(r->model, "foreleg"), 2);
  // The head came from the humanoid: the result has the quadruped's joints minus its head's plus
  // the humanoid head's.
  EXPECT_NE(r->model.mesh.num_vertices(), quad.mesh.num_vertices());
  // Symmetric inputs, a midline part: a symmetric result.
  const double before = std::max(symmetry_residual(quad.mesh.V), symmetry_residual(man.mesh.V));
  const double after = symmetry_residual(r->model.mesh.V);
  std::printf("symmetry residual: inputs %.4f, result %.4f\n", before, after);
  EXPECT_LT(after, 2 * before + 0.005);
}

TEST(ReplacePart, PairStaysAPair) {
  STICK(quad, "quadruped");
  STICK(man, "humanoid");
  // Humanoid legs for the quadruped's hind legs is not a same-label exchange: refused.
  EXPECT_FALSE(replace_part(quad, man, "leg").ok());
  auto r = replace_part(man, man, "arm");
  ASSERT_TRUE(r.ok()) << r.error().what();
  expect_valid(r->model);
  EXPECT_EQ(count_family(r->model, "arm"), 2);
}

TEST(ReplacePart, MissingLabelIsBadInput) {
  STICK(man, "humanoid");
  STICK(quad, "quadruped");
  auto r = replace_part(man, quad, "tail");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, ErrorKind::BadInput);
  EXPECT_NE(r.error().message.find("tail"), std::string::npos);
}
