// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <numeric>

#include "../shared/capsule_characters.hpp"
#include "chimera/evolve/shape_descriptor.hpp"

using namespace chimera;
using chimera::test_shapes::Capsule;
using chimera::test_shapes::mesh_capsules;
using Vec3 = Eigen::Vector3d;

namespace {
RiggedModel shape(const std::vector<Capsule>& cs, const std::vector<std::string>& labels) {
  RiggedModel m;
  m.mesh = mesh_capsules(cs, 0.04);
  for (const auto& l : labels) m.meta.parts.push_back({l, {}, {}, {}});
  return m;
}
// capsule_distance needs distinct end points; 1e-4 apart is a sphere at this grid step.
RiggedModel ball() { return shape({{Vec3(0, 0, 0), Vec3(0, 0, 1e-4), 0.5, ""}}, {"torso", "head"}); }
RiggedModel rod() { return shape({{Vec3(0, 0, -1), Vec3(0, 0, 1), 0.2, ""}}, {"torso", "tail"}); }
RiggedModel dumbbell() {
  return shape({{Vec3(0, 0, -0.8), Vec3(0, 0, 0.8), 0.1, ""}, {Vec3(0, 0, -0.8), Vec3(0, 0, -0.8001), 0.35, ""},
                {Vec3(0, 0, 0.8), Vec3(0, 0, 0.8001), 0.35, ""}},
               {"torso", "arm.L", "arm.R"});
}
}  // namespace

TEST(ShapeDescriptor, D2IsANormalizedHistogram) {
  const RiggedModel b = ball();
  const auto h = d2_distribution(b.mesh.V, b.mesh.F, 20000, 64, 7);
  ASSERT_EQ(h.size(), 64u);
  EXPECT_NEAR(std::accumulate(h.begin(), h.end(), 0.0), 1.0, 1e-12);
  // A sphere of diameter 1 inside a cube of diagonal sqrt(3): no distance above 1 / sqrt(3).
  double above = 0;
  for (int i = 0; i < 64; ++i)
    if ((i + 0.0) / 64 > 1.0 / std::sqrt(3.0) + 0.02) above += h[i];
  EXPECT_LT(above, 1e-9);
  // Sphere D2 density grows linearly in d (p(d) = d / 2 for a unit radius): the upper half of
  // the range holds far more mass than the lower.
  double lo = 0, hi = 0;
  for (int i = 0; i < 64; ++i) ((i + 0.5) / 64 < 0.5 / std::sqrt(3.0) ? lo : hi) += h[i];
  EXPECT_GT(hi, 2 * lo);
}

TEST(ShapeDescriptor, SeededAndDeterministic) {
  const RiggedModel b = rod();
  EXPECT_EQ(d2_distribution(b.mesh.V, b.mesh.F, 5000, 64, 3), d2_distribution(b.mesh.V, b.mesh.F, 5000, 64, 3));
  EXPECT_NE(d2_distribution(b.mesh.V, b.mesh.F, 5000, 64, 3), d2_distribution(b.mesh.V, b.mesh.F, 5000, 64, 4));
}

TEST(ShapeDescriptor, DistanceProperties) {
  const ShapeDescriptor a = shape_descriptor(ball()), b = shape_descriptor(rod()), c = shape_descriptor(dumbbell());
  EXPECT_DOUBLE_EQ(descriptor_distance(a, a), 0.0);
  EXPECT_DOUBLE_EQ(descriptor_distance(a, b), descriptor_distance(b, a));
  EXPECT_GT(descriptor_distance(a, b), 0.1);
  EXPECT_LE(descriptor_distance(a, b), 1.0);
  EXPECT_LE(descriptor_distance(a, c), descriptor_distance(a, b) + descriptor_distance(b, c) + 1e-12);
  // Invariant to scale and translation (distances are divided by the bounding diagonal).
  RiggedModel big = rod();
  big.mesh.V = (big.mesh.V * 3.0).rowwise() + Eigen::RowVector3d(5, -2, 1);
  EXPECT_LT(descriptor_distance(b, shape_descriptor(big)), 0.02);
  // Sampling noise between two seeds is far below the distance between different shapes.
  DescriptorOptions other;
  other.seed = 99;
  const double noise = descriptor_distance(b, shape_descriptor(rod(), other));
  EXPECT_LT(noise, 0.05);
  EXPECT_GT(descriptor_distance(b, c), 3 * noise);
}

TEST(ShapeDescriptor, CompositionCountsFamilies) {
  Metadata m;
  for (const char* l : {"torso", "arm.L", "arm.R", "arm.L", "arm.R", "head", "ear.L"}) m.parts.push_back({l, {}, {}, {}});
  const auto c = part_composition(m);
  auto at = [&](const std::string& f) {
    for (size_t i = 0; i < kCompositionFamilies.size(); ++i)
      if (f == kCompositionFamilies[i]) return c[i];
    return -1.0;
  };
  EXPECT_EQ(at("arm"), 4);
  EXPECT_EQ(at("torso"), 1);
  EXPECT_EQ(at("other"), 1);
  EXPECT_EQ(at("wing"), 0);
  // Same geometry, different composition: only the composition term differs.
  ShapeDescriptor x{part_composition(m), std::vector<double>(64, 1.0 / 64)}, y = x;
  y.composition[0] += 2;
  DescriptorOptions o;
  EXPECT_NEAR(descriptor_distance(x, y, o), o.composition_weight * 2.0 / (2 * 7 + 2), 1e-12);
}
