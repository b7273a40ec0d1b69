// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The evolve tests' shapes: tests/shared's capsule stick figures, put through the real ingest
// (watertight, frame, template rig, labels, parts, symmetry) like any repository entry. Each is
// ingested the first time a test asks for it (a function-local cache, not a suite fixture).
#include <gtest/gtest.h>

#include <map>
#include <string>

#include "../shared/capsule_characters.hpp"
#include "chimera/core/skin.hpp"
#include "chimera/core/topology.hpp"
#include "chimera/evolve/symmetry_residual.hpp"
#include "chimera/ingest/ingest_character.hpp"

namespace chimera::test_evolve {

inline const Result<RiggedModel>& stick(const std::string& which) {
  static std::map<std::string, Result<RiggedModel>> cache;
  if (auto it = cache.find(which); it != cache.end()) return it->second;
  RiggedModel in;
  in.mesh = test_shapes::mesh_capsules(which == "humanoid" ? test_shapes::stick_humanoid()
                                                           : test_shapes::stick_quadruped(),
                                       0.03);
  in.meta.name = which;
  IngestOptions o;
  o.character_class = which == "humanoid" ? CharacterClass::Humanoid : CharacterClass::Quadruped;
  auto r = ingest_character(in, o);
  Result<RiggedModel> m = r ? Result<RiggedModel>(std::move(r->model)) : Result<RiggedModel>(r.error());
  if (m) m->meta.name = which;
  return cache.emplace(which, std::move(m)).first->second;
}

// The checks every tool result must pass, spelled out rather than through check_tool_result, so
// that a bug in that function cannot hide a bad result.
inline void expect_valid(const RiggedModel& m) {
  EXPECT_EQ(validate_model(m), "");
  const TopologyReport t = analyze_topology(m.mesh.F, m.mesh.num_vertices());
  EXPECT_TRUE(t.closed()) << t.boundary_edges << " boundary edges";
  EXPECT_TRUE(t.manifold());
  EXPECT_TRUE(t.oriented());
  EXPECT_EQ(t.components, 1);
  ASSERT_EQ(m.weights.rows(), m.mesh.num_vertices());
  for (int v = 0; v < m.weights.outerSize(); ++v) {
    double sum = 0;
    for (SkinWeights::InnerIterator it(m.weights, v); it; ++it) {
      ASSERT_GE(it.value(), 0.0);
      sum += it.value();
    }
    ASSERT_NEAR(sum, 1.0, 1e-6) << "vertex " << v;
  }
  EXPECT_NEAR(m.mesh.V.col(1).minCoeff(), 0.0, 1e-9) << "rests on y = 0";
}

inline int count_family(const RiggedModel& m, const std::string& family) {
  int n = 0;
  for (const Part& p : m.meta.parts) {
    const std::string& l = p.label;
    if (l == family || l == family + ".L" || l == family + ".R") ++n;
  }
  return n;
}

#define STICK(var, which)                                                   \
  const Result<RiggedModel>& var##_r = chimera::test_evolve::stick(which);  \
  ASSERT_TRUE(var##_r.ok()) << which << ": " << var##_r.error().what();     \
  const RiggedModel& var = var##_r.value()

}  // namespace chimera::test_evolve
