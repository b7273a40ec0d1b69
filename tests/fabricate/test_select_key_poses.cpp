// SPDX-License-Identifier: GPL-3.0-or-later
// Choosing the instants of a clip to print: the best margins among the instants that rest, spread
// over the clip; filled evenly when too few stand.
#include <gtest/gtest.h>

#include <algorithm>

#include "chimera/fabricate/select_key_poses.hpp"

using namespace chimera;

namespace {
std::vector<KeyPoseScore> scores(const std::vector<double>& margins, const std::vector<bool>& rests, double duration) {
  std::vector<KeyPoseScore> s;
  for (size_t i = 0; i < margins.size(); ++i) {
    KeyPoseScore k;
    k.time = duration * i / margins.size();
    k.margin = margins[i];
    k.rests = rests[i];
    s.push_back(k);
  }
  return s;
}
}  // namespace

TEST(SelectKeyPoses, BestStandingInstantsAtLeastHalfASpacingApart) {
  // 8 instants over 8 s; the two best (at 2 s and 3 s) are too close for both to be taken.
  const auto s = scores({-1, 0.5, 5, 4, -2, 3, 0.2, -0.5}, {true, true, true, true, true, true, true, true}, 8);
  const auto t = select_key_poses(s, 8, 3);
  ASSERT_EQ(t.size(), 3u);
  // 5 (at 2 s) and 3 (at 5 s); 4 (at 3 s), 0.5 (at 1 s) and 0.2 (at 6 s) are within 4/3 s of those,
  // the rest do not stand: the third is filled evenly, the instant nearest 0 s.
  EXPECT_EQ(t, (std::vector<double>{0, 2, 5}));
}

TEST(SelectKeyPoses, InstantsThatDoNotRestOrStandAreNotChosenFirst) {
  const auto s = scores({9, 1, 2, 3}, {false, true, true, true}, 4);
  const auto t = select_key_poses(s, 4, 1);
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t[0], 3);  // the best margin that rests, not the 9 that tips over
}

TEST(SelectKeyPoses, TooFewStandingFillsEvenly) {
  // Nothing stands: evenly over the clip, as --key-poses even would.
  const auto s = scores({-3, -2, -1, -4, -5, -6}, {true, true, true, true, true, true}, 6);
  EXPECT_EQ(select_key_poses(s, 6, 3), (std::vector<double>{0, 2, 4}));
  // One stands: it, then the evenly spaced ones not yet taken.
  const auto one = scores({-3, -2, 4, -4, -5, -6}, {true, true, true, true, true, true}, 6);
  const auto t = select_key_poses(one, 6, 3);
  ASSERT_EQ(t.size(), 3u);
  EXPECT_NE(std::find(t.begin(), t.end(), 2.0), t.end());
  EXPECT_TRUE(std::is_sorted(t.begin(), t.end()));
}
