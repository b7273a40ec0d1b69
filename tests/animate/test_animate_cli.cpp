// SPDX-License-Identifier: GPL-3.0-or-later
// chimera animate and chimera poses: outputs, errors, and the exported glb checked by the pinned
// Khronos glTF-Validator and three.js (tests/external's scripts), which must see a vertex move.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <fstream>
#include <sstream>

#include "../cli/process.hpp"
#include "../shared/external_tool.hpp"
#include "../shared/node_checkers.hpp"
#include "chimera/io/load.hpp"
#include "chimera/io/save.hpp"
#include "../shared/ingested.hpp"
#include "synthetic_rigs.hpp"

using namespace chimera;
using chimera::test::node_json;
using chimera::test::run;
using chimera::test::RunResult;
using chimera::test::ScratchDir;
using json = nlohmann::json;
namespace fs = std::filesystem;

namespace {


// The synthetic creatures' capsule skins are rigid (synthetic_rigs.hpp: each capsule on one joint)
// and tear at every bend by construction (25x on a walk's first frame): the CLI tests that use them
// for export and validation lift the surface check's limit.
const char* const kRigidSkin = "1000";

fs::path skinned_creature(const ScratchDir& dir, test::CreatureSpec spec, const std::string& name) {
  RiggedModel m = test::creature(spec);
  test::add_capsule_skin(m);
  const fs::path f = dir / name;
  EXPECT_TRUE(io::save_model(m, f).ok());
  return f;
}

void expect_one_line_error(const RunResult& r, const std::string& what) {
  EXPECT_EQ(r.exit_code, 2) << r.err;
  ASSERT_EQ(r.err_lines().size(), 1u) << r.err;
  EXPECT_EQ(r.err_lines()[0].rfind("chimera: error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
}

TEST(AnimateCli, DefaultGivesALeggedCreatureAWalkThatValidatesAndPlaysInThree) {
  ScratchDir dir;
  test::CreatureSpec spec;
  spec.leg_pairs = 3;
  spec.wings = true;
  const fs::path in = skinned_creature(dir, spec, "hexapod.glb"), out = dir / "walk.glb";
  // The capsule skin is rigid (each capsule on one joint), so it tears at every bend by
  // construction: the surface check's limit is lifted for these fixtures (kRigidSkin).
  const RunResult r = run({CHIMERA_EXE, "animate", in.string(), "--out", out.string(), "--json", "--max-stretch", kRigidSkin});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["mode"], "walk");
  EXPECT_EQ(j["legs"], 6);
  EXPECT_EQ(j["wings"], true);
  EXPECT_EQ(j["tail"], true);
  auto back = io::load_model(out);
  ASSERT_TRUE(back.ok()) << back.error().what();
  ASSERT_FALSE(back->clips.empty());
  EXPECT_EQ(back->clips[0].name, "walk");
  CHIMERA_REQUIRE_TOOL(chimera::test::missing_node_tools());
  const json v = node_json("validate.mjs", {out.string()});
  ASSERT_TRUE(v.is_object());
  EXPECT_EQ(v["errors"], 0) << v.dump();
  const double D = back->clips[0].duration();
  const json t = node_json("three_load.mjs", {out.string(), "--sample", "walk", "0", std::to_string(D / 2)});
  ASSERT_TRUE(t.is_object());
  EXPECT_GT(t["sample"]["moved"].get<double>(), 0.05) << t.dump();
}

TEST(AnimateCli, GaitTrotFlapAndBvh) {
  ScratchDir dir;
  test::CreatureSpec spec;
  spec.wings = true;
  spec.upper_body = true;
  const fs::path in = skinned_creature(dir, spec, "winged_centaur.glb");
  for (const std::vector<std::string>& flags :
       {std::vector<std::string>{"--gait", "trot"}, std::vector<std::string>{"--flap"},
        std::vector<std::string>{"--bvh", (fs::path(CHIMERA_DATA_DIR) / "mocap_cmu_131" / "131_01.bvh").string()}}) {
    const fs::path out = dir / "out.glb";
    std::vector<std::string> argv{CHIMERA_EXE, "animate", in.string(), "--max-stretch", kRigidSkin};
    argv.insert(argv.end(), flags.begin(), flags.end());
    argv.insert(argv.end(), {"--out", out.string(), "--json"});
    const RunResult r = run(argv);
    ASSERT_EQ(r.exit_code, 0) << flags[0] << ": " << r.err;
    const json j = json::parse(r.out);
    EXPECT_GT(j["channels"].get<int>(), 0) << flags[0];
    if (flags[0] == "--bvh") EXPECT_EQ(j["upper_body"], true);
    fs::remove(out);
  }
}

// The README's example (man, ingested, with 131_01) and CesiumMan with 131_03: the body stays
// whole (surface check under 8x at every instant, reported), the capture's root drives the hips,
// stance feet slip at most 5% of the leg; a tighter --max-stretch is an error naming clip, time
// and joint, and writes nothing.
TEST(AnimateCli, BvhOntoManAndCesiumManKeepsTheSurfaceWhole) {
  ScratchDir dir;
  const fs::path mocap = fs::path(CHIMERA_DATA_DIR) / "mocap_cmu_131";
  for (const auto& [file, capture] : {std::pair<std::string, std::string>{"man/man.off", "131_01"},
                                      std::pair<std::string, std::string>{"cesium_man/CesiumMan.glb", "131_03"}}) {
    const Result<RiggedModel>& m = test::ingested(file);
    ASSERT_TRUE(m.ok()) << m.error().what();
    const fs::path in = dir / (fs::path(file).stem().string() + ".glb"), out = dir / "out.glb";
    ASSERT_TRUE(io::save_model(m.value(), in).ok());
    const std::string bvh = (mocap / (capture + ".bvh")).string();
    // The man as the repository stores him: 4 influences per vertex in the glb. A plain top-4 cut of
    // his bone-heat weights left neighbours at his right shoulder on different joints and tore a
    // 1.3 mm edge 10x when the performer raises the right arm (2.2 s); the continuous cut
    // (core/skin.hpp top_influences) keeps him under the default limit, with no --max-stretch.
    const RunResult r = run({CHIMERA_EXE, "animate", in.string(), "--bvh", bvh, "--out", out.string(), "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.err, "");
    const json j = json::parse(r.out);
    const json& sc = j["surface_check"];
    std::printf("[%s <- %s] surface check: stretch %.2fx at %.2f s (%s), bone distance %.3f of the height; root %s; "
                "foot slip %s\n",
                file.c_str(), capture.c_str(), sc["max_stretch"].get<double>(), sc["stretch_time_s"].get<double>(),
                sc["stretch_joint"].get<std::string>().c_str(), sc["bone_distance_height"].get<double>(),
                j["root_joint"].get<std::string>().c_str(), j.value("foot_slip", json::object()).dump().c_str());
    EXPECT_LT(sc["max_stretch"].get<double>(), 8.0);
    EXPECT_GE(sc["samples"].get<int>(), 24);
    EXPECT_EQ(sc["clip"], capture);
    if (capture == "131_01") {
      ASSERT_TRUE(j.contains("foot_slip"));
      EXPECT_LE(j["foot_slip"]["leg_lengths"].get<double>(), 0.05);
    }
    ASSERT_TRUE(fs::exists(out));
    fs::remove(out);
    // The same with a limit the clip exceeds: one line naming clip, time and joint; no file.
    const RunResult bad = run({CHIMERA_EXE, "animate", in.string(), "--bvh", bvh, "--max-stretch", "1.01", "--out", out.string()});
    expect_one_line_error(bad, "clip '" + capture + "' stretches an edge");
    EXPECT_NE(bad.err.find(" s (joint "), std::string::npos) << bad.err;
    EXPECT_FALSE(fs::exists(out));
  }
  // A capture whose Frames: count is wrong loads with one warning line; the clip is written.
  {
    std::ifstream f(mocap / "131_01.bvh");
    std::stringstream ss;
    ss << f.rdbuf();
    std::string text = ss.str();
    const size_t at = text.find("Frames: 994");
    ASSERT_NE(at, std::string::npos);
    text.replace(at, 11, "Frames: 1000");
    const fs::path wrong = dir / "wrong_count.bvh", in = dir / "man.glb", out = dir / "counted.glb";
    std::ofstream(wrong) << text;
    const RunResult r =
        run({CHIMERA_EXE, "animate", in.string(), "--bvh", wrong.string(), "--max-stretch", "12", "--out", out.string()});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    ASSERT_EQ(r.err_lines().size(), 1u) << r.err;
    EXPECT_EQ(r.err_lines()[0].rfind("chimera: warning: " + wrong.string() + ": 'Frames: 1000' but 994", 0), 0u) << r.err;
    EXPECT_TRUE(fs::exists(out));
  }
}

TEST(AnimateCli, BadInputIsOneLineAndWritesNothing) {
  ScratchDir dir;
  test::CreatureSpec legless;
  legless.leg_pairs = 0;
  legless.tail = false;
  const fs::path in = skinned_creature(dir, legless, "blob.glb"), out = dir / "out.glb";
  expect_one_line_error(run({CHIMERA_EXE, "animate", in.string(), "--gait", "walk", "--out", out.string()}), "no legs");
  expect_one_line_error(run({CHIMERA_EXE, "animate", in.string(), "--clip", "Run", "--out", out.string()}),
                        "no clip named 'Run'");
  const fs::path alien = dir / "alien.bvh";
  std::ofstream(alien) << "HIERARCHY\nROOT Blob\n{\n OFFSET 0 0 0\n CHANNELS 3 Xrotation Yrotation Zrotation\n"
                          " End Site\n {\n  OFFSET 0 1 0\n }\n}\nMOTION\nFrames: 2\nFrame Time: 0.1\n0 0 0\n10 0 0\n";
  expect_one_line_error(run({CHIMERA_EXE, "animate", in.string(), "--bvh", alien.string(), "--out", out.string()}),
                        "no BVH joint maps");
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(run({CHIMERA_EXE, "animate", in.string(), "--flap", "--gait", "walk", "--out", out.string()}).exit_code, 2);
}

TEST(PosesCli, WritesGlbObjAndJsonPerSample) {
  ScratchDir dir;
  const fs::path in = skinned_creature(dir, {}, "quad.glb"), walk = dir / "walk.glb";
  ASSERT_EQ(run({CHIMERA_EXE, "animate", in.string(), "--gait", "walk", "--out", walk.string(), "--max-stretch", kRigidSkin})
                .exit_code,
            0);
  const fs::path out = dir / "poses";
  const RunResult r = run({CHIMERA_EXE, "poses", walk.string(), "--clip", "walk", "--samples", "4", "--out", out.string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (int i = 0; i < 4; ++i) {
    char stem[32];
    std::snprintf(stem, sizeof stem, "pose_%03d", i);
    EXPECT_TRUE(fs::exists(out / (std::string(stem) + ".glb"))) << stem;
    EXPECT_TRUE(fs::exists(out / (std::string(stem) + ".obj"))) << stem;
  }
  const json p = json::parse(test::read_text(out / "poses.json"));
  ASSERT_EQ(p["poses"].size(), 4u);
  auto m = io::load_model(walk);
  ASSERT_TRUE(m.ok());
  ASSERT_EQ(p["poses"][0]["joints"].size(), static_cast<size_t>(m->skeleton.size()));
  // The posed files differ: the second pose's mesh is not the first's.
  auto a = io::load_model(out / "pose_000.glb"), b = io::load_model(out / "pose_002.glb");
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_GT((a->mesh.V - b->mesh.V).cwiseAbs().maxCoeff(), 0.05);
  // Joint transforms in the JSON are the clip's.
  const auto local = sample_clip(m->skeleton, *m->find_clip("walk"), p["poses"][2]["time_s"].get<double>());
  const auto& jt = p["poses"][2]["joints"][0];
  EXPECT_NEAR(jt["translation"][2].get<double>(), local[0].t.z(), 1e-6);
  expect_one_line_error(run({CHIMERA_EXE, "poses", walk.string(), "--clip", "fly", "--samples", "2", "--out", (dir / "x").string()}),
                        "no clip named 'fly'");
}

}  // namespace
