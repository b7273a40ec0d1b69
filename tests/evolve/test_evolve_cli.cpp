// SPDX-License-Identifier: GPL-3.0-or-later
// `chimera evolve` end to end on the bundled repository: the issue's command, then --continue,
// the errors, and byte-identical output for a seed. Every suggestion is checked by the library
// (one closed 2-manifold, rigged, normalized weights) and by the pinned Khronos glTF-Validator
// and three.js GLTFLoader (tests/external, as test_external.cpp runs them).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <map>
#include <set>

#include "../shared/file_bytes.hpp"
#include "../cli/process.hpp"
#include "../shared/external_tool.hpp"
#include "chimera/animate/clip_surface_check.hpp"
#include "../shared/node_checkers.hpp"
#include "chimera/core/skin.hpp"
#include "chimera/core/topology.hpp"
#include "chimera/evolve/symmetry_residual.hpp"
#include "chimera/io/load.hpp"

using chimera::test::describe;
using chimera::test::run;
using chimera::test::RunResult;
using chimera::test::ScratchDir;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

using chimera::test::node_json;

const fs::path kData = CHIMERA_DATA_DIR;
const std::string kExe = CHIMERA_EXE;

json read_json(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

using chimera_test::read_bytes;

// Relative path -> contents of every file under dir.
std::map<std::string, std::string> tree(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out[fs::relative(e.path(), dir).string()] = read_bytes(e.path());
  return out;
}

bool one_error_line(const RunResult& r) {
  return r.err.rfind("chimera: error: ", 0) == 0 && r.err.find('\n') == r.err.size() - 1;
}

}  // namespace

TEST(EvolveCli, IssueCommandContinueErrorsAndDeterminism) {
  ScratchDir tmp;
  const fs::path repo = tmp / "repo";
  // The repository, ingested once for this test.
  const RunResult in = run({kExe, "ingest", (kData / "cesium_man/CesiumMan.glb").string(),
                            (kData / "fox/Fox.glb").string(), (kData / "frankie/Frankie.iqm").string(),
                            (kData / "dino/dino.off").string(), "--repo", repo.string(), "--quiet"});
  ASSERT_EQ(in.exit_code, 0) << in.err;

  const fs::path out = tmp / "run";
  const std::vector<std::string> cmd{kExe, "evolve", "--repo", repo.string(), "--from", "cesium_man,fox,frankie,dino",
                                     "--generations", "3", "--count", "12", "--out", out.string(), "--json"};
  const RunResult r = run(cmd);
  ASSERT_EQ(r.exit_code, 0) << describe(cmd, r);
  const json summary = json::parse(r.out);
  ASSERT_EQ(summary["generations"].size(), 3u);
  for (const auto& g : summary["generations"]) {
    EXPECT_EQ(g["suggestions"], 12);
    EXPECT_GT(g["diversity"].get<double>(), 0.0);
    std::printf("generation %d: diversity %.4f, %d tried, %d failed, %d implausible\n", g["generation"].get<int>(),
                g["diversity"].get<double>(), g["candidates"].get<int>(), g["failed"].get<int>(),
                g["implausible"].get<int>());
    // Every clip written passed the surface check (issue 24); the numbers are in the summary.
    const json& sc = g["surface_check"];
    std::printf("  surface check: %d clips written, largest stretch %.2fx (%s), %d over the limit; %d clips dropped, the "
                "worst %s\n",
                sc["clips"].get<int>(), sc["max_stretch"].get<double>(), sc["worst"].get<std::string>().c_str(),
                sc["over_limit"].get<int>(), sc["dropped"].get<int>(), sc["dropped_worst"].get<std::string>().c_str());
    EXPECT_GE(sc["clips"].get<int>(), 12);
    EXPECT_EQ(sc["over_limit"], 0) << sc.dump();
    EXPECT_LT(sc["max_stretch"].get<double>(), sc["limit"].get<double>()) << sc.dump();
  }

  const json lineage = read_json(out / "lineage.json");
  std::map<int, json> by_id;
  for (const auto& s : lineage["shapes"]) by_id[s["id"]] = s;
  std::set<std::string> tools;
  int suggestions = 0, centaurs = 0;
  double worst_residual = 0, worst_input_residual = 0, worst_stretch = 1;
  std::string worst_what;
  for (const auto& [id, s] : by_id) {
    const fs::path glb = out / s["file"].get<std::string>();
    ASSERT_TRUE(fs::exists(glb)) << glb;
    auto m = chimera::io::load_model(glb);
    ASSERT_TRUE(m.ok()) << m.error().what();
    const double res = chimera::symmetry_residual(m->mesh.V);
    if (s["tool"] == "input") {
      worst_input_residual = std::max(worst_input_residual, res);
      continue;
    }
    ++suggestions;
    tools.insert(s["tool"].get<std::string>());
    EXPECT_GE(s["parents"].size(), 1u);
    for (int p : s["parents"]) EXPECT_LT(p, id) << "parents precede their offspring";
    EXPECT_TRUE(fs::exists(glb.parent_path() / (s["name"].get<std::string>() + ".png")));
    const auto t = chimera::analyze_topology(m->mesh.F, m->mesh.num_vertices());
    EXPECT_TRUE(t.closed() && t.manifold() && t.oriented()) << glb;
    EXPECT_EQ(t.components, 1) << glb;
    EXPECT_TRUE(m->rigged()) << glb;
    EXPECT_EQ(chimera::validate_weights(m->weights, 1e-5), "") << glb;
    // Every clip in the file, re-checked from the file itself, keeps the surface whole.
    for (const chimera::Clip& c : m->clips) {
      const chimera::SurfaceCheck sc = chimera::clip_surface_check(*m, c);
      EXPECT_LT(sc.max_stretch, 8.0) << glb << " clip " << c.name << " at " << sc.stretch_time << " s";
      worst_stretch = std::max(worst_stretch, sc.max_stretch);
    }
    for (const chimera::SourceClip& c : m->source_clips) {
      const chimera::SurfaceCheck sc = chimera::clip_surface_check(*m, c.clip);
      EXPECT_LT(sc.max_stretch, 8.0) << glb << " source clip " << c.source << ":" << c.clip.name;
      worst_stretch = std::max(worst_stretch, sc.max_stretch);
    }
    if (res > worst_residual) worst_what = "#" + std::to_string(id) + " " + s["tool"].get<std::string>() + " " +
                                           s["detail"].get<std::string>();
    worst_residual = std::max(worst_residual, res);
    // Centaur: a humanoid's upper body (arms) on a four-legged or bird body (combine).
    if (s["tool"] == "combine") {
      int arms = 0, legs = 0;
      for (const auto& p : m->meta.parts) {
        arms += p.label.rfind("arm.", 0) == 0;
        legs += p.label.rfind("foreleg.", 0) == 0 || p.label.rfind("hindleg.", 0) == 0 || p.label.rfind("leg.", 0) == 0;
      }
      EXPECT_GE(arms, 2) << glb;
      EXPECT_GE(legs, 2) << glb;
      ++centaurs;
    }
    const std::string missing = chimera::test::missing_node_tools();
    ASSERT_TRUE(missing.empty() || chimera::test::allow_skip()) << missing << "; run scripts/bootstrap, or set CHIMERA_ALLOW_SKIP=1";
    if (missing.empty()) {
      std::string log;
      const json v = node_json("validate.mjs", {glb.string()}, nullptr, &log);
      ASSERT_TRUE(v.is_object()) << log;
      EXPECT_EQ(v["errors"], 0) << glb << "\n" << v.dump(1);
      const json th = node_json("three_load.mjs", {glb.string()}, nullptr, &log);
      ASSERT_TRUE(th.is_object()) << log;
      EXPECT_GE(th["skinned_meshes"].get<int>(), 1) << glb;
      // Every suggestion moves: main's clips or the automatic one (animate stage) first, then
      // its parts' source clips as "SOURCE:CLIP" animations.
      EXPECT_GE(m->clips.size(), 1u) << glb;
      EXPECT_EQ(th["clips"].size(), m->clips.size() + m->source_clips.size()) << glb;
    } else {
      ADD_FAILURE() << "node or tests/external/node_modules missing: run scripts/bootstrap";
    }
  }
  std::printf("largest edge stretch of any clip of any suggestion, re-checked from the files: %.2fx\n", worst_stretch);
  EXPECT_EQ(suggestions, 36);
  EXPECT_EQ(tools, (std::set<std::string>{"combine", "increase", "insert", "replace"}));
  EXPECT_GE(centaurs, 1);
  std::printf("symmetry residual (RMS mirrored-vertex distance / diagonal): inputs up to %.4f, suggestions up to %.4f "
              "(%s)\n",
              worst_input_residual, worst_residual, worst_what.c_str());
  EXPECT_LT(worst_residual, 0.03);
  for (int g = 1; g <= 3; ++g) {
    const std::string html = read_bytes(out / ("gen_" + std::to_string(g)) / "gallery.html");
    EXPECT_NE(html.find("GLTFLoader"), std::string::npos);
    EXPECT_EQ(html.find("http://"), std::string::npos) << "no CDN";
    EXPECT_EQ(html.find("https://"), std::string::npos) << "no CDN";
  }
  EXPECT_TRUE(fs::exists(out / "three/build/three.module.js"));
  EXPECT_TRUE(fs::exists(out / "three/examples/jsm/loaders/GLTFLoader.js"));

  // --continue steers towards the picks: two suggestions of generation 3.
  std::vector<int> gen3;
  for (const auto& [id, s] : by_id)
    if (s["generation"] == 3) gen3.push_back(id);
  ASSERT_GE(gen3.size(), 2u);
  const std::vector<int> picked{gen3[1], gen3[4 % gen3.size()]};
  const RunResult c = run({kExe, "evolve", "--continue", out.string(), "--select",
                           std::to_string(picked[0]) + "," + std::to_string(picked[1]), "--json"});
  ASSERT_EQ(c.exit_code, 0) << c.err;
  const json after = read_json(out / "lineage.json");
  std::set<int> steered(picked.begin(), picked.end());
  int gen4 = 0, descend = 0;
  std::set<int> used_picks;
  for (const auto& s : after["shapes"]) {  // in id order, so parents come before children
    if (s["generation"] != 4) continue;
    ++gen4;
    bool d = false;
    for (int p : s["parents"])
      if (steered.count(p)) {
        d = true;
        used_picks.insert(p);
      }
    descend += d;
  }
  EXPECT_EQ(gen4, 12);
  EXPECT_GE(descend, gen4 / 2) << "offspring of the selected shapes in generation 4";
  EXPECT_EQ(used_picks.size(), 2u) << "both picks became parents";
  EXPECT_TRUE(fs::exists(out / "gen_4/gallery.html"));

  // One-line errors, exit 2.
  for (const auto& bad : std::vector<std::vector<std::string>>{
           {kExe, "evolve", "--repo", repo.string(), "--from", "cesium_man,nosuch", "--out", (tmp / "x").string()},
           {kExe, "evolve", "--repo", repo.string(), "--from", "", "--out", (tmp / "y").string()},
           {kExe, "evolve", "--repo", repo.string(), "--from", "fox,,dino", "--out", (tmp / "y").string()},
           {kExe, "evolve", "--repo", repo.string(), "--from", "fox", "--out", out.string()},
           {kExe, "evolve", "--continue", out.string(), "--select", "999"},
           {kExe, "evolve", "--continue", out.string(), "--select", "3x"},
           {kExe, "evolve", "--continue", (tmp / "nothing").string()}}) {
    const RunResult e = run(bad);
    EXPECT_EQ(e.exit_code, 2) << describe(bad, e);
    EXPECT_TRUE(one_error_line(e)) << describe(bad, e);
  }
  EXPECT_FALSE(fs::exists(tmp / "x"));
  EXPECT_NE(run({kExe, "evolve", "--repo", repo.string(), "--from", "cesium_man,nosuch", "--out",
                 (tmp / "x").string()})
                .err.find("nosuch"),
            std::string::npos);

  // The same seed gives identical files; another seed does not.
  auto small = [&](const fs::path& o, const std::string& seed) {
    return run({kExe, "evolve", "--repo", repo.string(), "--from", "Fox,CesiumMan", "--count", "4", "--seed", seed,
                "--out", o.string()});
  };
  ASSERT_EQ(small(tmp / "a", "7").exit_code, 0);
  ASSERT_EQ(small(tmp / "b", "7").exit_code, 0);
  ASSERT_EQ(small(tmp / "c", "8").exit_code, 0);
  const auto ta = tree(tmp / "a"), tb = tree(tmp / "b"), tc = tree(tmp / "c");
  EXPECT_GT(ta.size(), 10u);
  EXPECT_TRUE(ta == tb) << "same seed, different files";
  EXPECT_FALSE(ta == tc) << "another seed gave the same run";
}
