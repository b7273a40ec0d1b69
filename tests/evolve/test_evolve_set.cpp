// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <set>

#include "chimera/evolve/evolve_set.hpp"
#include "evolve_shapes.hpp"

using namespace chimera;
using namespace chimera::test_evolve;

namespace {
Individual with(double fitness, std::vector<double> d2) {
  Individual x;
  x.fitness = fitness;
  x.descriptor.composition = std::vector<double>(kCompositionFamilies.size(), 1.0);
  x.descriptor.d2 = std::move(d2);
  return x;
}
std::vector<double> spike(int bin) {
  std::vector<double> h(4, 0.0);
  h[bin] = 1.0;
  return h;
}
}  // namespace

TEST(EvolveSet, SelectionTradesFitnessForDiversity) {
  // Two near-copies of the fittest shape and one different, slightly less fit shape.
  std::vector<Individual> pool{with(1.0, spike(0)), with(0.99, spike(0)), with(0.8, spike(3))};
  const auto k2 = select_diverse(pool, 2, 0.5, {});
  ASSERT_EQ(k2.size(), 2u);
  EXPECT_EQ(k2[0], 0);  // the fittest first
  EXPECT_EQ(k2[1], 2);  // then the different one, not the fitter copy
  // lambda = 1: fitness alone.
  EXPECT_EQ(select_diverse(pool, 2, 1.0, {})[1], 1);
  EXPECT_NEAR(set_diversity({pool[0], pool[2]}, {}), 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(set_diversity({pool[0], pool[1]}, {}), 0.0);
}

TEST(EvolveSet, GenerationIsDeterministicAndSteered) {
  STICK(man, "humanoid");
  STICK(quad, "quadruped");
  EvolveOptions o;
  o.count = 4;
  o.seed = 5;
  std::vector<Individual> inputs(2);
  inputs[0].id = 0;
  inputs[0].name = "humanoid";
  inputs[0].model = man;
  inputs[1].id = 1;
  inputs[1].name = "quadruped";
  inputs[1].model = quad;
  for (auto& x : inputs) score_individual(x, o);
  std::vector<const Individual*> pop{&inputs[0], &inputs[1]};

  const auto cands = enumerate_candidates(pop, o.max_parent_faces);
  std::set<std::string> tools;
  for (const auto& c : cands) tools.insert(c.tool);
  EXPECT_EQ(tools, (std::set<std::string>{"combine", "increase", "insert", "replace"}));

  auto a = evolve_generation(pop, 1, 2, o);
  auto b = evolve_generation(pop, 1, 2, o);
  ASSERT_TRUE(a.ok()) << a.error().what();
  ASSERT_TRUE(b.ok());
  ASSERT_EQ(a->suggestions.size(), 4u);
  ASSERT_EQ(b->suggestions.size(), 4u);
  for (size_t i = 0; i < 4; ++i) {
    const Individual &x = a->suggestions[i], &y = b->suggestions[i];
    EXPECT_EQ(x.id, static_cast<int>(2 + i));
    EXPECT_EQ(x.generation, 1);
    EXPECT_EQ(x.parents, y.parents);
    EXPECT_EQ(x.tool, y.tool);
    EXPECT_EQ(x.detail, y.detail);
    ASSERT_EQ(x.model.mesh.V.rows(), y.model.mesh.V.rows());
    EXPECT_TRUE(x.model.mesh.V == y.model.mesh.V) << "suggestion " << i << " differs between runs";
    expect_valid(x.model);
    EXPECT_FALSE(x.parents.empty());
  }
  EXPECT_GT(a->diversity, 0.0);

  // Steering: with the quadruped selected, most offspring descend from it.
  inputs[1].preference = 1.0;
  for (auto& x : inputs) score_individual(x, o);
  o.count = 6;
  auto s = evolve_generation(pop, 1, 2, o);
  ASSERT_TRUE(s.ok()) << s.error().what();
  int from_selected = 0;
  for (const auto& x : s->suggestions) {
    const bool has = std::find(x.parents.begin(), x.parents.end(), 1) != x.parents.end();
    from_selected += has;
    if (has) EXPECT_GT(x.preference, 0.0);
  }
  EXPECT_GE(from_selected, 4) << "of " << s->suggestions.size();
}

TEST(EvolveSet, CancelStopsTheGenerationBetweenToolApplications) {
  STICK(man, "humanoid");
  STICK(quad, "quadruped");
  EvolveOptions o;
  o.count = 4;
  o.threads = 1;
  std::vector<Individual> inputs(2);
  inputs[0].id = 0;
  inputs[0].name = "humanoid";
  inputs[0].model = man;
  inputs[1].id = 1;
  inputs[1].name = "quadruped";
  inputs[1].model = quad;
  for (auto& x : inputs) score_individual(x, o);
  std::vector<const Individual*> pop{&inputs[0], &inputs[1]};
  // The flag goes up after the second tool application: no third one starts.
  int polls = 0, applied = 0;
  o.progress = [&](int done, int) { applied = done; };
  o.cancelled = [&] { return ++polls > 2; };
  auto r = evolve_generation(pop, 1, 2, o);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message, "cancelled");
  EXPECT_EQ(applied, 2);
  // Never raised: the same generation as without the hook.
  o.cancelled = [] { return false; };
  o.progress = nullptr;
  auto a = evolve_generation(pop, 1, 2, o);
  o.cancelled = nullptr;
  auto b = evolve_generation(pop, 1, 2, o);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->suggestions.size(), b->suggestions.size());
  for (size_t i = 0; i < a->suggestions.size(); ++i) EXPECT_EQ(a->suggestions[i].detail, b->suggestions[i].detail);
}
