// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include "chimera/rig/medial_graph.hpp"
#include "chimera/rig/reduce_template.hpp"

using namespace chimera;

// Brute force over each class's template: every non-root joint lies on exactly one reduced bone's
// chain, the chains' lengths add up to the template's bone lengths, and mirrors pair up.
TEST(ReduceTemplate, ChainsCoverEveryJointOnceAndKeepTheLengths) {
  for (CharacterClass c : {CharacterClass::Humanoid, CharacterClass::Quadruped, CharacterClass::Bird}) {
    const SkeletonTemplate& t = skeleton_template(c);
    const ReducedSkeleton r = reduce_template(t);
    ASSERT_FALSE(r.joints.empty());
    EXPECT_EQ(t.joints[r.joints[0]].parent, -1);
    std::vector<int> seen(t.size(), 0);
    double chains = 0, bones = 0;
    for (const ReducedBone& b : r.bones) {
      for (int j : b.chain) ++seen[j];
      EXPECT_EQ(b.chain.back(), r.joints[b.child]);
      chains += b.length;
      // Inner chain joints have one child: they are the degree-2 joints the reduction removes.
      for (size_t k = 0; k + 1 < b.chain.size(); ++k) EXPECT_EQ(t.children(b.chain[k]).size(), 1u);
    }
    for (int j = 0; j < t.size(); ++j) {
      EXPECT_EQ(seen[j], t.joints[j].parent < 0 ? 0 : 1) << t.joints[j].name;
      if (t.joints[j].parent >= 0) bones += (t.joints[j].position - t.joints[t.joints[j].parent].position).norm();
    }
    EXPECT_NEAR(chains, bones, 1e-12);
    for (size_t rj = 0; rj < r.joints.size(); ++rj) EXPECT_EQ(r.mirror[r.mirror[rj]], static_cast<int>(rj));
  }
}

// A hand-made curve skeleton: a trunk, a long side branch and a 3 cm stub. Long edges are
// subdivided to at most max_edge, radii come from the surface points, and only the stub is pruned.
TEST(MedialGraph, SubdividesLongEdgesAndPrunesShortEndBranches) {
  CurveSkeleton cs;
  cs.P.resize(5, 3);
  cs.P << 0, 0, 0, 0, 0.5, 0, 0, 1, 0, 0.3, 1, 0, 0.03, 0.5, 0;
  cs.E.resize(4, 2);
  cs.E << 0, 1, 1, 2, 2, 3, 1, 4;
  cs.surface.resize(5, 3);
  for (int i = 0; i < 5; ++i) {
    cs.surface.row(i) = cs.P.row(i) + Eigen::RowVector3d(0, 0, 0.05);
    cs.vertices.push_back({i});
  }
  MatrixX3d V(2, 3);
  V << -0.1, 0, -0.1, 0.4, 1, 0.1;
  const MedialGraph g = medial_graph(V, MatrixX3i(0, 3), cs);
  EXPECT_DOUBLE_EQ(g.height, 1.0);
  ASSERT_GT(g.num_nodes(), 5);
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(g.radius[i], 0.05, 1e-12);
  for (int i = 0; i < g.num_nodes(); ++i)
    for (int j : g.adj[i]) EXPECT_LE((g.P.row(i) - g.P.row(j)).norm(), 0.02 + 1e-12);
  EXPECT_TRUE(g.pruned[4]);   // the stub: 0.03 < 0.06 of the height
  EXPECT_FALSE(g.pruned[3]);  // the side branch: 0.3
  EXPECT_FALSE(g.pruned[0]);  // the trunk's end: 0.5
}
