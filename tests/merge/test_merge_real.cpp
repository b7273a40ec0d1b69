// SPDX-License-Identifier: GPL-3.0-or-later
// The four real cases, on characters ingested from data/ (once each per test binary):
// a CesiumMan head onto the Fox, Frankie's wings onto the camel, the humanoid torso of `man` onto
// the elephant in place of its neck and head (a centaur), and an extra pair of arms on CesiumMan.
// Each result is one closed 2-manifold without self-intersections, with weights >= 0 summing to
// 1, main's clips, and survives a glb round trip. Set CHIMERA_MERGE_OUT to a directory to keep
// the glb files (for the external validators).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>

#include "../cli/process.hpp"
#include "chimera/core/self_intersection.hpp"
#include "chimera/core/topology.hpp"
#include "chimera/ingest/ingest_character.hpp"
#include "chimera/io/load.hpp"
#include "chimera/io/save.hpp"
#include "chimera/merge/merge_part.hpp"
#include "../shared/ingested.hpp"

using namespace chimera;
namespace fs = std::filesystem;

namespace {

const fs::path kData = CHIMERA_DATA_DIR;

fs::path out_dir() {
  if (const char* d = std::getenv("CHIMERA_MERGE_OUT"); d && *d) {
    fs::create_directories(d);
    return d;
  }
  static const chimera::test::ScratchDir d;  // this process's own, removed at exit
  return d.path();
}

// Ingested once per binary (tests/shared/ingested.hpp), also saved to CHIMERA_MERGE_OUT when set.
const Result<RiggedModel>& ingested(const std::string& relative) {
  const Result<RiggedModel>& r = test::ingested(relative);
  if (r.ok() && std::getenv("CHIMERA_MERGE_OUT"))
    (void)io::save_model(r.value(), out_dir() / ("ingested_" + fs::path(relative).stem().string() + ".glb"));
  return r;
}

std::string labels(const RiggedModel& m) { return part_labels(m.meta); }

void print_steps(const std::string& name, const PartMergeResult& r) {
  for (const auto& s : r.steps) {
    const MergeReport& m = s.report;
    std::printf(
        "[%s] %s %s%s: loops %d/%d, seam %d faces min %.1f deg mean E_r %.3f | naive %.1f deg %.3f (%d "
        "intersecting) | ms remove %.1f place %.1f hole %.1f surface %.1f skeleton %.2f weights %.1f total %.1f | "
        "region %d | band %.1f edges%s\n",
        name.c_str(), s.part_label.c_str(), s.onto_label.empty() ? "at " : "onto ",
        s.onto_label.empty() ? s.at_joint.c_str() : s.onto_label.c_str(), s.main_loop_vertices, s.part_loop_vertices,
        s.seam.faces, s.seam.min_angle_deg, s.seam.mean_regularity, s.naive_seam.min_angle_deg,
        s.naive_seam.mean_regularity, s.naive_intersections, s.remove_ms, s.place_ms, s.hole_ms, m.surface_ms,
        m.skeleton_ms, m.carry_ms + m.occluder_ms + m.dirty_ms + m.heat_ms, m.total_ms, m.region_vertices, s.max_band,
        s.warped ? ", warped" : "");
  }
}

void check_result(const std::string& name, const RiggedModel& main, const PartMergeResult& r) {
  const RiggedModel& m = r.model;
  print_steps(name, r);
  EXPECT_EQ(validate_model(m), "");
  const TopologyReport t = analyze_topology(m.mesh.F, m.mesh.num_vertices());
  EXPECT_TRUE(t.closed()) << t.boundary_edges << " boundary edges";
  EXPECT_TRUE(t.manifold()) << t.nonmanifold_edges << " / " << t.nonmanifold_vertices;
  EXPECT_TRUE(t.oriented());
  EXPECT_EQ(t.components, 1);
  const auto hits = self_intersecting_faces(m.mesh.V, m.mesh.F, 10);
  EXPECT_TRUE(hits.empty()) << hits.size() << " intersecting pairs, first " << hits[0].first << " " << hits[0].second;
  ASSERT_EQ(m.weights.rows(), m.mesh.num_vertices());
  for (int v = 0; v < m.weights.outerSize(); ++v) {
    double sum = 0;
    for (SkinWeights::InnerIterator it(m.weights, v); it; ++it) {
      ASSERT_GE(it.value(), 0.0) << "vertex " << v;
      sum += it.value();
    }
    ASSERT_NEAR(sum, 1.0, 1e-6) << "vertex " << v;
  }
  ASSERT_EQ(m.clips.size(), main.clips.size());
  // Main's clips, less the channels of the joints a replaced part took away.
  for (size_t c = 0; c < main.clips.size(); ++c) {
    EXPECT_EQ(m.clips[c].name, main.clips[c].name);
    EXPECT_NEAR(m.clips[c].duration(), main.clips[c].duration(), 1e-9);
    EXPECT_GT(m.clips[c].channels.size(), 0u);
    for (const auto& ch : m.clips[c].channels) ASSERT_LT(ch.joint, m.skeleton.size());
    EXPECT_LE(m.clips[c].channels.size(), main.clips[c].channels.size());
  }
  const fs::path file = out_dir() / (name + ".glb");
  ASSERT_TRUE(io::save_model(m, file).ok());
  auto back = io::load_model(file);
  ASSERT_TRUE(back.ok()) << back.error().what();
  EXPECT_EQ(back->skeleton.size(), m.skeleton.size());
  EXPECT_EQ(back->clips.size(), m.clips.size());
  EXPECT_EQ(back->meta.parts.size(), m.meta.parts.size());
  EXPECT_TRUE(analyze_topology(back->mesh.F, back->mesh.num_vertices()).closed());
}

#define INGESTED(var, path)                                                     \
  const Result<RiggedModel>& var##_r = ingested(path);                          \
  ASSERT_TRUE(var##_r.ok()) << path << ": " << var##_r.error().what();          \
  const RiggedModel& var = var##_r.value()

}  // namespace

TEST(MergeReal, CesiumManHeadOntoFox) {
  INGESTED(fox, "fox/Fox.glb");
  INGESTED(man, "cesium_man/CesiumMan.glb");
  ASSERT_FALSE(find_parts(fox.meta, "head").empty()) << labels(fox);
  ASSERT_FALSE(find_parts(man.meta, "head").empty()) << labels(man);
  auto r = merge_part(fox, man, "head");
  ASSERT_TRUE(r.ok()) << r.error().what();
  ASSERT_EQ(r->steps.size(), 1u);
  check_result("fox_cesium_head", fox, *r);
}

TEST(MergeReal, FrankieWingsOntoCamel) {
  INGESTED(camel, "camel/camel.off");
  INGESTED(frankie, "frankie/Frankie.iqm");
  ASSERT_FALSE(find_parts(frankie.meta, "wing").empty()) << labels(frankie);
  PartMergeOptions o;
  o.at_joint = "chest";
  auto r = merge_part(camel, frankie, "wing", o);
  ASSERT_TRUE(r.ok()) << r.error().what();
  EXPECT_GE(r->steps.size(), 2u);
  check_result("camel_frankie_wings", camel, *r);
}

TEST(MergeReal, ManTorsoOntoElephantCentaur) {
  INGESTED(elephant, "elephant/elephant.off");
  INGESTED(man, "man/man.off");
  ASSERT_FALSE(find_parts(man.meta, "torso").empty()) << labels(man);
  ASSERT_FALSE(find_parts(elephant.meta, "neck").empty()) << labels(elephant);
  PartMergeOptions o;
  o.onto = "neck";
  auto r = merge_part(elephant, man, "torso", o);
  ASSERT_TRUE(r.ok()) << r.error().what();
  ASSERT_EQ(r->steps.size(), 1u);
  // The slanted oval neck against the man's waist leaves a band about 7 edges wide: bridged as
  // placed it is all slivers (min angle 0.05 degrees). Refinement grades it (7.8 degrees, mean E_r
  // 0.20) now that a split may not sharpen an angle below 3 degrees; before, it ran away into
  // degenerate needles, the self-intersection test refused it, and only smoothing was left
  // (0.09 degrees, mean E_r 0.68).
  EXPECT_TRUE(r->steps[0].smoothed);
  EXPECT_GT(r->steps[0].seam.min_angle_deg, 3.0);
  EXPECT_LT(r->steps[0].seam.mean_regularity, 0.5);
  // The torso came with its arms and head.
  EXPECT_FALSE(find_parts(r->model.meta, "arm").empty()) << labels(r->model);
  EXPECT_FALSE(find_parts(r->model.meta, "head").empty()) << labels(r->model);
  check_result("elephant_man_centaur", elephant, *r);
}

TEST(MergeReal, ExtraArmsOnCesiumMan) {
  INGESTED(man, "cesium_man/CesiumMan.glb");
  ASSERT_EQ(find_parts(man.meta, "arm").size(), 2u) << labels(man);
  PartMergeOptions o;
  o.at_joint = "Skeleton_torso_joint_2";
  auto r = merge_part(man, man, "arm", o);
  ASSERT_TRUE(r.ok()) << r.error().what();
  ASSERT_EQ(r->steps.size(), 2u);
  EXPECT_EQ(find_parts(r->model.meta, "arm").size(), 4u);
  check_result("cesium_man_four_arms", man, *r);
}
