// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "chimera/core/skin.hpp"

using namespace chimera;

namespace {

std::map<int, double> as_map(const std::vector<Influence>& row) {
  std::map<int, double> m;
  for (const Influence& i : row) m[i.joint] += i.weight;
  return m;
}

double l1(const std::map<int, double>& a, const std::map<int, double>& b) {
  double d = 0;
  for (const auto& [j, w] : a) d += std::abs(w - (b.count(j) ? b.at(j) : 0.0));
  for (const auto& [j, w] : b)
    if (!a.count(j)) d += w;
  return d;
}

}  // namespace

TEST(TopInfluences, RowsWithinKAreOnlyRenormalized) {
  const SkinWeights w = make_weights(2, 5, {{{0, 0.5}, {3, 0.25}, {4, 0.25}}, {{1, 2.0}, {2, 2.0}}});
  const auto top = top_influences(w, 4);
  EXPECT_EQ(as_map(top[0]), (std::map<int, double>{{0, 0.5}, {3, 0.25}, {4, 0.25}}));
  EXPECT_EQ(as_map(top[1]), (std::map<int, double>{{1, 0.5}, {2, 0.5}}));
}

TEST(TopInfluences, CutTakesTheNextWeightOffTheKept) {
  // Brute force by hand: weights 0.4 0.3 0.15 0.1 0.05, k = 2 -> (0.4-0.15, 0.3-0.15) / 0.4.
  const SkinWeights w = make_weights(1, 5, {{{0, 0.4}, {1, 0.3}, {2, 0.15}, {3, 0.1}, {4, 0.05}}});
  const auto m = as_map(top_influences(w, 2)[0]);
  ASSERT_EQ(m.size(), 2u);
  EXPECT_NEAR(m.at(0), 0.25 / 0.4, 1e-12);
  EXPECT_NEAR(m.at(1), 0.15 / 0.4, 1e-12);
}

TEST(TopInfluences, NeighboursWhoseKthAndNextSwapAgree) {
  // Two vertices of one edge near the neck's base: four joints in common, the fourth and fifth
  // weights (upper arm, head) nearly equal and in opposite order. A plain top-4 gives one the upper
  // arm and the other the head at ~0.13 each (L1 apart ~0.27); the continuous cut keeps them close.
  const SkinWeights w = make_weights(2, 6,
                                     {{{0, 0.45}, {1, 0.22}, {2, 0.125}, {3, 0.103}, {4, 0.102}},
                                      {{0, 0.45}, {1, 0.22}, {2, 0.125}, {4, 0.103}, {3, 0.102}}});
  const auto top = top_influences(w, 4);
  for (const auto& row : top) {
    double sum = 0;
    for (const Influence& i : row) sum += i.weight;
    EXPECT_NEAR(sum, 1.0, 1e-12);
    EXPECT_LE(row.size(), 4u);
  }
  EXPECT_LT(l1(as_map(top[0]), as_map(top[1])), 0.01);
  // And the cut is continuous: as the gap between the 4th and 5th weights closes, their share goes to 0.
  for (double gap : {0.02, 0.01, 0.001}) {
    const SkinWeights g = make_weights(1, 5, {{{0, 0.45}, {1, 0.22}, {2, 0.125}, {3, 0.1 + gap}, {4, 0.1}}});
    const auto m = as_map(top_influences(g, 4)[0]);
    EXPECT_NEAR(m.at(3), gap / (0.45 + 0.22 + 0.125 + gap - 0.3), 1e-12);
  }
}

TEST(TopInfluences, EqualWeightsBeyondKFallBackToAPlainCut) {
  const SkinWeights w = make_weights(1, 5, {{{0, 0.2}, {1, 0.2}, {2, 0.2}, {3, 0.2}, {4, 0.2}}});
  const auto top = top_influences(w, 4);
  ASSERT_EQ(top[0].size(), 4u);  // ties by lower joint index
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(top[0][k].joint, k);
    EXPECT_NEAR(top[0][k].weight, 0.25, 1e-12);
  }
}
