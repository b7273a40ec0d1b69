// SPDX-License-Identifier: GPL-3.0-or-later
// The whole stage on the bundled Fox (ingested as a repository entry would be), its Survey clip's
// three key poses: every piece closed, every pose standing by an independent centre of mass with
// the voids subtracted, joints with the requested clearance; then the CLI's files sliced by
// PrusaSlicer with every layer present, and its errors.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "../cli/process.hpp"
#include "../shared/external_tool.hpp"
#include "chimera/fabricate/fabricate_model.hpp"
#include "chimera/ingest/ingest_character.hpp"
#include "chimera/io/load.hpp"
#include "chimera/io/save.hpp"
#include "chimera/merge/merge_part.hpp"
#include "solid_checks.hpp"

using namespace chimera;
using chimera::test::chimera_run;
namespace fs = std::filesystem;

namespace {
const fs::path kData = CHIMERA_DATA_DIR;

const RiggedModel& fox() {
  static RiggedModel m = [] {
    auto loaded = io::load_model(kData / "fox/Fox.glb");
    EXPECT_TRUE(loaded.ok());
    auto in = ingest_character(*loaded);
    EXPECT_TRUE(in.ok()) << in.error().what();
    return in->model;
  }();
  return m;
}

// This process's own scratch folder (mkdtemp), removed at exit: no fixed name under /tmp.
const chimera::test::ScratchDir& scratch() {
  static const chimera::test::ScratchDir d;
  return d;
}

fs::path fox_file() {
  const fs::path p = scratch() / "fox.glb";
  if (!fs::exists(p)) EXPECT_TRUE(io::save_model(fox(), p).ok());
  return p;
}
}  // namespace

TEST(FabricateReal, FoxSurveyPiecesClosedPosesStandJointsClear) {
  const RiggedModel& m = fox();
  const Clip* c = m.find_clip("Survey");
  ASSERT_NE(c, nullptr);
  FabricateOptions o;
  o.height_mm = 160;  // at 120 mm the Fox's lower legs (4.6 mm inradius) cannot hold a 2 mm ball
  auto r = fabricate_model(m, clip_poses(m, *c, 3), o);
  ASSERT_TRUE(r.ok()) << r.error().what();
  EXPECT_GE(r->pieces.size(), 3u);
  for (const auto& p : r->pieces) EXPECT_EQ(test_checks::watertight_problem(p.mesh), "") << p.name;
  ASSERT_EQ(r->posed.size(), 3u);
  for (size_t k = 0; k < r->posed.size(); ++k) {
    const Mesh& posed = r->posed[k];
    const auto [vol, com] = test_checks::volume_and_centroid(posed);  // voids are inner shells
    const double ymin = posed.V.col(1).minCoeff();
    EXPECT_NEAR(ymin, 0.0, 1e-6);
    std::vector<Eigen::Vector2d> contact;
    for (int i = 0; i < posed.V.rows(); ++i)
      if (posed.V(i, 1) <= ymin + o.balance.contact_tolerance) contact.emplace_back(posed.V(i, 0), posed.V(i, 2));
    EXPECT_GT(test_checks::hull_depth(contact, Eigen::Vector2d(com.x(), com.z())), 0.0) << "pose " << k;
  }
  int hinges_or_balls = 0;
  for (const auto& j : r->joints) {
    if (!j.keep || j.parent_piece < 0) continue;
    ++hinges_or_balls;
    EXPECT_GE(j.wall, o.min_wall_mm - 1e-9) << j.name;
    EXPECT_GE(j.clearance, o.joint.clearance - 1e-9) << j.name;
    EXPECT_GE(j.piece_gap, o.joint.clearance - 1e-9) << j.name;
  }
  EXPECT_GE(hinges_or_balls, 5);  // neck, tail, two forelegs, two hind legs
}

TEST(FabricateReal, CliWritesSliceablePrintFiles) {
  const fs::path out = scratch() / "cli";
  fs::remove_all(out);
  auto run = chimera_run({"fabricate", fox_file().string(), "--out", out.string(), "--clip", "Survey", "--height-mm", "160"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  ASSERT_TRUE(fs::exists(out / "print.3mf"));
  ASSERT_TRUE(fs::exists(out / "poses/pose_0.stl"));
  std::ifstream in(out / "report.json");
  const auto rep = nlohmann::json::parse(in);
  EXPECT_EQ(rep["poses"].size(), 3u);
  for (const auto& p : rep["poses"]) EXPECT_GT(p["after"]["margin_mm"].get<double>(), 0.0);
  EXPECT_FALSE(rep["joints"].empty());
  CHIMERA_REQUIRE_TOOL(chimera::test::missing_program("prusa-slicer"));
  std::vector<fs::path> files{out / "print.3mf"};
  for (const auto& e : fs::directory_iterator(out / "pieces")) files.push_back(e.path());
  for (const auto& f : files) {
    // Expected height: the piece's (or the assembly's) z extent from the file itself.
    double height = rep["height_mm"].get<double>();
    if (f.extension() == ".stl") {
      const Mesh m = test_checks::read_binary_stl(f);
      height = m.V.col(2).maxCoeff() - m.V.col(2).minCoeff();
    }
    const int layers = test_checks::prusa_layers(f, scratch() / "slice.gcode");
    ASSERT_GE(layers, 0) << f;
    EXPECT_GE(layers, static_cast<int>(height / 0.2) - 1) << f << " height " << height;
  }
}

TEST(FabricateReal, BadInputsFailWithoutFiles) {
  const fs::path out = scratch() / "bad";
  fs::remove_all(out);
  auto at120 = chimera_run({"fabricate", fox_file().string(), "--out", out.string()});
  EXPECT_EQ(at120.exit_code, 2);
  EXPECT_NE(at120.err.find("raise --height-mm"), std::string::npos) << at120.err;
  auto unknown = chimera_run({"fabricate", fox_file().string(), "--out", out.string(), "--keep-joint", "nope"});
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.err.find("no joint named 'nope'"), std::string::npos) << unknown.err;
  auto tiny = chimera_run({"fabricate", fox_file().string(), "--out", out.string(), "--height-mm", "15",
                           "--keep-joint", "b_Head_05"});
  EXPECT_EQ(tiny.exit_code, 2);
  EXPECT_NE(tiny.err.find("no room"), std::string::npos) << tiny.err;
  auto unrigged = chimera_run({"fabricate", (kData / "camel/camel.off").string(), "--out", out.string()});
  EXPECT_EQ(unrigged.exit_code, 2);
  EXPECT_EQ(std::count(unrigged.err.begin(), unrigged.err.end(), '\n'), 1) << unrigged.err;
  RiggedModel still = fox();
  still.clips.clear();
  const fs::path still_file = scratch() / "still.glb";
  ASSERT_TRUE(io::save_model(still, still_file).ok());
  auto no_poses = chimera_run({"fabricate", still_file.string(), "--out", out.string()});
  EXPECT_EQ(no_poses.exit_code, 2);
  EXPECT_NE(no_poses.err.find("no clip"), std::string::npos) << no_poses.err;
  EXPECT_FALSE(fs::exists(out));
}

// The centaur of tests/merge (man's torso onto the elephant in place of its neck and head), in three
// poses of its human arms and neck.
TEST(FabricateReal, CentaurPiecesClosedPosesStand) {
  auto ingest = [](const char* rel) {
    auto loaded = io::load_model(kData / rel);
    EXPECT_TRUE(loaded.ok());
    auto in = ingest_character(*loaded);
    if (!in.ok() && in.error().message.find("not a solid") != std::string::npos) {
      IngestOptions o;  // as tests/merge: man.off is wrapped rather than kept self-intersecting
      o.watertight.keep_closed_self_intersecting = false;
      in = ingest_character(*loaded, o);
    }
    EXPECT_TRUE(in.ok()) << in.error().what();
    return in->model;
  };
  RiggedModel elephant = ingest("elephant/elephant.off"), man = ingest("man/man.off");
  PartMergeOptions mo;
  mo.onto = "neck";
  auto merged = merge_part(elephant, man, "torso", mo);
  ASSERT_TRUE(merged.ok()) << merged.error().what();
  const RiggedModel& m = merged->model;
  PoseSet ps;
  for (double a : {-80.0, 80.0, 0.0}) {
    Pose p = rest_pose(m.skeleton);
    for (const auto& [name, deg] : std::vector<std::pair<std::string, double>>{
             {"upper_arm.L.001", a}, {"upper_arm.R.001", a}, {"neck", -a / 2}}) {
      const int j = m.skeleton.find(name);
      ASSERT_GE(j, 0) << name;
      p[j].r = m.skeleton.joints[j].rest.r * Eigen::AngleAxisd(deg * M_PI / 180, Eigen::Vector3d::UnitX());
    }
    ps.key.push_back(p);
    ps.names.push_back("arms " + std::to_string(static_cast<int>(a)));
  }
  FabricateOptions o;
  auto r = fabricate_model(m, ps, o);
  ASSERT_TRUE(r.ok()) << r.error().what();
  EXPECT_GE(r->pieces.size(), 5u);
  for (const auto& p : r->pieces) EXPECT_EQ(test_checks::watertight_problem(p.mesh), "") << p.name;
  for (size_t k = 0; k < r->posed.size(); ++k) {
    const auto [vol, com] = test_checks::volume_and_centroid(r->posed[k]);
    std::vector<Eigen::Vector2d> contact;
    for (int i = 0; i < r->posed[k].V.rows(); ++i)
      if (r->posed[k].V(i, 1) <= o.balance.contact_tolerance) contact.emplace_back(r->posed[k].V(i, 0), r->posed[k].V(i, 2));
    EXPECT_GT(test_checks::hull_depth(contact, Eigen::Vector2d(com.x(), com.z())), 0.0) << "pose " << k;
  }
  for (const auto& j : r->joints)
    if (j.keep && j.parent_piece >= 0) {
      EXPECT_GE(j.clearance, o.joint.clearance - 1e-9) << j.name;
      EXPECT_GE(j.wall, o.min_wall_mm - 1e-9) << j.name;
    }
}
