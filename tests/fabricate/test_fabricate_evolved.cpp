// SPDX-License-Identifier: GPL-3.0-or-later
// Issue 7's "Done when", end to end through the CLI as a user runs it: the bundled CesiumMan, Fox,
// Frankie and dino ingested, one generation of 12 evolved (seed 1), and three of the suggestions
// fabricated at 200 mm: a centaur (CesiumMan's torso on the dino) and a biped (CesiumMan with the
// dino's head), each posed by animate's standing clip (`chimera animate --survey`), and a
// four-legged one (the Fox with Frankie's tail) in three frames of the walk it carries, one of
// which leans over its diagonal support and only stands once carved. Everything is checked from
// the written files, without the library: every piece watertight, every pose's centre of mass
// (carved voids subtracted) inside its support, clearances, and PrusaSlicer slicing every file.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "../cli/process.hpp"
#include "../shared/external_tool.hpp"
#include "../shared/made_once.hpp"
#include "solid_checks.hpp"

using chimera::Mesh;
using chimera::test::run;
using chimera::test::RunResult;
using chimera::test::ScratchDir;
using nlohmann::json;
namespace fs = std::filesystem;
namespace tc = chimera::test_checks;

namespace {
const fs::path kData = CHIMERA_DATA_DIR;
const std::string kExe = CHIMERA_EXE;
constexpr double kHeight = 200;      // mm: at 160 the CesiumMan's arms (4 mm inradius) hold no 2 mm ball
constexpr double kClearance = 0.4;   // the default
constexpr double kContact = 0.8;     // BalanceOptions::contact_tolerance

json read_json(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

struct Evolved {
  ScratchDir dir;  // this test's own outputs
  fs::path run_dir;
  json lineage;
  std::string error;
};

const char* const kInputs[] = {"cesium_man/CesiumMan.glb", "fox/Fox.glb", "frankie/Frankie.iqm", "dino/dino.off"};

// The repository and one generation, made once for every test of this file (each runs in its own
// process under ctest) and kept in the build directory until chimera or an input changes.
void make_evolved(Evolved& x) {
  std::string key = chimera::test::file_stamp(kExe);
  for (const char* in : kInputs) key += " " + chimera::test::file_stamp(kData / in);
  const fs::path shared = chimera::test::made_once(fs::path(kExe).parent_path() / "test-cache", "fabricate_evolved", key,
                                                   [&](const fs::path& d) {
    std::vector<std::string> argv{kExe, "ingest"};
    for (const char* in : kInputs) argv.push_back((kData / in).string());
    argv.insert(argv.end(), {"--repo", (d / "repo").string(), "--quiet"});
    const RunResult in = run(argv);
    if (in.exit_code != 0) {
      x.error = "ingest: " + in.err;
      return false;
    }
    const RunResult ev = run({kExe, "evolve", "--repo", (d / "repo").string(), "--from", "cesium_man,fox,frankie,dino",
                              "--generations", "1", "--count", "12", "--seed", "1", "--out", (d / "run").string()});
    if (ev.exit_code != 0) x.error = "evolve: " + ev.err;
    return ev.exit_code == 0;
  });
  if (shared.empty()) {
    if (x.error.empty()) x.error = "the shared repository and generation could not be made";
    return;
  }
  x.run_dir = shared / "run";
  x.lineage = read_json(x.run_dir / "lineage.json");
}

Evolved& evolved() {
  static Evolved e;
  static const bool made = (make_evolved(e), true);
  (void)made;
  return e;
}

// The suggestion of generation 1 made by `tool` with `detail` (lineage.json), as a file.
fs::path suggestion(const std::string& tool, const std::string& detail) {
  for (const auto& s : evolved().lineage["shapes"])
    if (s["generation"] == 1 && s["tool"] == tool && s.value("detail", "") == detail)
      return evolved().run_dir / s["file"].get<std::string>();
  return {};
}

struct Fabricated {
  json report;
  fs::path dir;
};

// `chimera fabricate` into a fresh directory; fails the test on a non-zero exit.
Fabricated fabricate(const fs::path& in, const std::string& name, std::vector<std::string> extra) {
  Fabricated f;
  f.dir = evolved().dir / ("fab_" + name);
  std::vector<std::string> argv{kExe, "fabricate", in.string(), "--out", f.dir.string(), "--height-mm", "200", "--json"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  const RunResult r = run(argv);
  EXPECT_EQ(r.exit_code, 0) << name << ": " << r.err;
  if (r.exit_code == 0) f.report = read_json(f.dir / "report.json");
  return f;
}

// Every check of the issue on one fabricated creature, from its files.
void check_printable(const Fabricated& f, const std::string& name, size_t min_poses) {
  ASSERT_FALSE(f.report.is_null()) << name;
  // Pieces: welded edges each shared by exactly two faces, consistent orientation, positive volume.
  int pieces = 0;
  for (const auto& e : fs::directory_iterator(f.dir / "pieces")) {
    const Mesh m = tc::read_binary_stl(e.path());
    ASSERT_GT(m.F.rows(), 0) << e.path();
    EXPECT_EQ(tc::watertight_problem(m), "") << name << " " << e.path().filename();
    ++pieces;
  }
  EXPECT_GE(pieces, 3) << name;
  EXPECT_EQ(static_cast<size_t>(pieces), f.report["pieces"].size()) << name;
  // Poses: the assembled STL holds every piece with its voids as inner shells, so the divergence
  // theorem over all its triangles gives the carved figure's centre of mass.
  ASSERT_GE(f.report["poses"].size(), min_poses) << name;
  for (const auto& p : f.report["poses"]) {
    const Mesh posed = tc::read_binary_stl(f.dir / p["file"].get<std::string>());
    ASSERT_GT(posed.F.rows(), 0) << name;
    const auto [vol, com] = tc::volume_and_centroid(posed);
    EXPECT_GT(vol, 0) << name;
    const double zmin = posed.V.col(2).minCoeff();
    EXPECT_NEAR(zmin, 0.0, 1e-3) << name << " rests on z = 0";
    std::vector<Eigen::Vector2d> contact;
    for (int i = 0; i < posed.V.rows(); ++i)
      if (posed.V(i, 2) <= zmin + kContact) contact.emplace_back(posed.V(i, 0), posed.V(i, 1));
    const double depth = tc::hull_depth(contact, Eigen::Vector2d(com.x(), com.y()));
    EXPECT_GT(depth, 0.0) << name << " pose " << p["name"];
    EXPECT_GT(p["after"]["margin_mm"].get<double>(), 0.0) << name;
    std::printf("[%s] pose %s: margin %.2f -> %.2f mm (independent %.2f mm)\n", name.c_str(), p["name"].get<std::string>().c_str(),
                p["before"]["margin_mm"].get<double>(), p["after"]["margin_mm"].get<double>(), depth);
  }
  // Joints: the clearance measured between each mechanism's moving surfaces.
  int joints = 0;
  for (const auto& j : f.report["joints"]) {
    if (!j["kept"].get<bool>() || !j.contains("clearance_mm")) continue;
    EXPECT_GE(j["clearance_mm"].get<double>(), kClearance - 1e-6) << name << " " << j["name"];
    ++joints;
  }
  EXPECT_GE(joints, 2) << name;
  EXPECT_GE(f.report["measured"]["min_clearance_mm"].get<double>(), kClearance - 1e-6) << name;
  std::printf("[%s] %d pieces, %d joints, min clearance %.3f mm, min wall %.2f mm, carved %.0f mm^3\n", name.c_str(), pieces,
              joints, f.report["measured"]["min_clearance_mm"].get<double>(), f.report["measured"]["min_wall_mm"].get<double>(),
              f.report["carving"]["carved_volume_mm3"].get<double>());
  // The slicer takes every piece and the 3MF, with every layer present.
  CHIMERA_REQUIRE_TOOL(chimera::test::missing_program("prusa-slicer"));
  std::vector<fs::path> files{f.dir / "print.3mf"};
  for (const auto& e : fs::directory_iterator(f.dir / "pieces")) files.push_back(e.path());
  for (const auto& file : files) {
    double height = kHeight;
    if (file.extension() == ".stl") {
      const Mesh m = tc::read_binary_stl(file);
      height = m.V.col(2).maxCoeff() - m.V.col(2).minCoeff();
    }
    const int layers = tc::prusa_layers(file, f.dir / "slice.gcode");
    ASSERT_GE(layers, 0) << name << " " << file;
    EXPECT_GE(layers, static_cast<int>(height / 0.2) - 1) << name << " " << file << " height " << height;
  }
}

// `chimera animate --survey` (legs planted, head, arms and tail moving) into the scratch dir.
fs::path surveyed(const fs::path& in, const std::string& name) {
  const fs::path out = evolved().dir / (name + "_survey.glb");
  const RunResult r = run({kExe, "animate", in.string(), "--survey", "--out", out.string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return out;
}
}  // namespace

TEST(FabricateEvolved, CentaurStandsInThreeSurveyPoses) {
  ASSERT_EQ(evolved().error, "");
  const fs::path in = suggestion("combine", "torso of CesiumMan onto neck");
  ASSERT_FALSE(in.empty()) << "no centaur in generation 1";
  check_printable(fabricate(surveyed(in, "centaur"), "centaur", {}), "centaur", 3);
}

TEST(FabricateEvolved, BipedStandsInThreeSurveyPoses) {
  ASSERT_EQ(evolved().error, "");
  // The replace of CesiumMan's head (the Fox with the dino's head is the same tool and detail).
  fs::path biped;
  for (const auto& s : evolved().lineage["shapes"])
    if (s["generation"] == 1 && s["tool"] == "replace" && s["detail"] == "head of dino" && s["parents"][0] == 0)
      biped = evolved().run_dir / s["file"].get<std::string>();
  ASSERT_FALSE(biped.empty()) << "no CesiumMan with the dino's head";
  check_printable(fabricate(surveyed(biped, "biped"), "biped", {}), "biped", 3);
}

TEST(FabricateEvolved, FourLeggedWalkNeedsCarvingToStand) {
  ASSERT_EQ(evolved().error, "");
  const fs::path in = suggestion("replace", "tail of Frankie");
  ASSERT_FALSE(in.empty()) << "no Fox with Frankie's tail";
  // Its walk (carried from the Fox) at 24 even instants; the user keeps 3/24, 8/24 and 15/24 of
  // the cycle. At 8/24 it leans over the diagonal pair of feet it stands on.
  std::vector<std::string> extra{"--key-poses", "even", "--pose-count", "24"};
  for (int k = 0; k < 24; ++k)
    if (k != 3 && k != 8 && k != 15) extra.insert(extra.end(), {"--drop-pose", std::to_string(k)});
  const Fabricated f = fabricate(in, "four_legged", extra);
  check_printable(f, "four_legged", 3);
  ASSERT_FALSE(f.report.is_null());
  // Standing is the centre of mass at least --min-margin-mm (1 mm by default) inside the support
  // polygon: a pose below that before carving and at or above it after was rescued by carving.
  const double need = 1.0;
  int rescued = 0;
  for (const auto& p : f.report["poses"])
    rescued += p["before"]["margin_mm"].get<double>() < need && p["after"]["margin_mm"].get<double>() >= need;
  EXPECT_GE(rescued, 1) << "no pose needed carving";
  EXPECT_GT(f.report["carving"]["carved_volume_mm3"].get<double>(), 0.0);
}
