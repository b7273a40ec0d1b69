// SPDX-License-Identifier: GPL-3.0-or-later
// `chimera ingest` and `chimera repo` as a user meets them: every bundled character goes in and
// comes out a labelled, segmented, watertight entry; a second ingest is a no-op; SIGKILL mid-way
// leaves a valid repository; bad input leaves the repository byte-for-byte unchanged.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "chimera/core/hash.hpp"
#include "chimera/core/similarity.hpp"
#include "chimera/core/topology.hpp"
#include "chimera/io/load.hpp"
#include "chimera/io/save.hpp"
#include "chimera/animate/clip_surface_check.hpp"
#include "chimera/repo/repository.hpp"
#include "process.hpp"

using chimera::test::describe;
using chimera::test::chimera_run;
using chimera::test::run;
using chimera::test::RunResult;
using chimera::test::ScratchDir;
using chimera::test::snapshot;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

const fs::path kData = CHIMERA_DATA_DIR;
const std::string kExe = CHIMERA_EXE;

struct Character {
  const char* name;   // entry name (the file stem)
  const char* file;   // under data/
  const char* cls;
};
const Character kCharacters[] = {
    {"Fox", "fox/Fox.glb", "quadruped"},
    {"CesiumMan", "cesium_man/CesiumMan.glb", "humanoid"},
    {"RiggedFigure", "rigged_figure/RiggedFigure.glb", "humanoid"},
    {"snoutx10k", "snoutx10k/snoutx10k.iqm", "humanoid"},
    {"Frankie", "frankie/Frankie.iqm", "bird"},
    {"man", "man/man.off", "humanoid"},
    {"armadillo", "armadillo/armadillo.off", "humanoid"},
    {"camel", "camel/camel.off", "quadruped"},
    {"elephant", "elephant/elephant.off", "quadruped"},
    {"dino", "dino/dino.off", "bird"},
};

json parse_json(const RunResult& r, const std::string& what) {
  try {
    return json::parse(r.out);
  } catch (const std::exception& e) {
    ADD_FAILURE() << what << " printed no JSON: " << e.what() << "\n" << r.out.substr(0, 500);
    return json::object();
  }
}

// The whole bundled set is ingested once (about 30 s) and every check below reads that repository;
// CTest runs each TEST in its own process, so they are steps of one test rather than a fixture.
struct Ingested {
  fs::path repo;
  std::vector<std::string> args;
  RunResult result;
};

json show(const Ingested& in, const std::string& name) {
  const RunResult r = chimera_run({"repo", "show", name, "--repo", in.repo.string(), "--json"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return parse_json(r, "repo show");
}

void AllTenCharactersIngest(const Ingested& in) {
  ASSERT_EQ(in.result.exit_code, 0) << describe(in.args, in.result);
  const json j = parse_json(in.result, "ingest --json");
  ASSERT_TRUE(j.is_array());
  ASSERT_EQ(j.size(), std::size(kCharacters));
  for (size_t i = 0; i < j.size(); ++i) {
    EXPECT_EQ(j[i]["status"], "added");
    EXPECT_EQ(j[i]["name"], kCharacters[i].name);
    EXPECT_EQ(j[i]["class"], kCharacters[i].cls) << kCharacters[i].name;
  }
  // Every carried clip is surface checked as loaded and as the entry plays it (issue 24): ingest
  // adds no tear (at most 1.5 times the artist's own stretch, or under the limit), and the number
  // reported is the entry's as read back from its glb.
  auto repository = chimera::repo::Repository::open(in.repo, false);
  ASSERT_TRUE(repository.ok()) << repository.error().what();
  int checked = 0;
  for (size_t i = 0; i < j.size(); ++i) {
    auto m = repository->load(j[i]["name"].get<std::string>());
    ASSERT_TRUE(m.ok()) << m.error().what();
    if (m->clips.empty()) {
      EXPECT_FALSE(j[i].contains("surface_check")) << j[i]["name"];
      continue;
    }
    ASSERT_TRUE(j[i].contains("surface_check")) << j[i]["name"];
    const json& sc = j[i]["surface_check"];
    ASSERT_EQ(sc["per_clip"].size(), m->clips.size()) << j[i]["name"];
    for (size_t k = 0; k < m->clips.size(); ++k) {
      const json& c = sc["per_clip"][k];
      EXPECT_EQ(c["clip"], m->clips[k].name);
      const double carried = c["max_stretch"].get<double>(), loaded = c["as_loaded_max_stretch"].get<double>();
      EXPECT_LT(carried, std::max(sc["limit"].get<double>(), 1.5 * loaded)) << j[i]["name"] << " " << c["clip"];
      const double reread = chimera::clip_surface_check(*m, m->clips[k]).max_stretch;
      EXPECT_NEAR(reread, carried, 0.02 * carried) << j[i]["name"] << " " << c["clip"];
      ++checked;
    }
  }
  EXPECT_GE(checked, 29);  // Fox 3, CesiumMan 1, RiggedFigure 1, snoutx10k 12, Frankie 12
}

void VerifyPasses(const Ingested& in) {
  const RunResult r = chimera_run({"repo", "verify", "--repo", in.repo.string(), "--json"});
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  const json j = parse_json(r, "repo verify");
  EXPECT_EQ(j["entries"], static_cast<int>(std::size(kCharacters)));
  EXPECT_TRUE(j["ok"].get<bool>()) << j.dump(2);
}

void ListShowsEveryEntry(const Ingested& in) {
  const RunResult r = chimera_run({"repo", "list", "--repo", in.repo.string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = parse_json(r, "repo list");
  std::set<std::string> names;
  for (const auto& e : j) names.insert(e["name"]);
  for (const auto& c : kCharacters) EXPECT_TRUE(names.count(c.name)) << c.name;
}

// The invariants the issue asks of every entry, read back from the repository's glb file.
void EntriesAreLabelledSolidsWithPartsAndSymmetry(const Ingested& in) {
  auto repository = chimera::repo::Repository::open(in.repo, false);
  ASSERT_TRUE(repository.ok()) << repository.error().what();
  const std::set<std::string> vocabulary = {"hips", "torso", "neck", "head", "tail", "arm.L", "arm.R", "leg.L", "leg.R",
                                            "foreleg.L", "foreleg.R", "hindleg.L", "hindleg.R", "wing.L", "wing.R"};
  for (const auto& c : kCharacters) {
    SCOPED_TRACE(c.name);
    auto m = repository->load(c.name);
    ASSERT_TRUE(m.ok()) << m.error().what();
    const chimera::TopologyReport t = chimera::analyze_topology(m->mesh.F, m->mesh.num_vertices());
    EXPECT_TRUE(t.closed() && t.manifold() && t.oriented());
    EXPECT_EQ(t.components, 1);
    // Canonical frame: resting on y = 0, symmetric about x = 0.
    EXPECT_NEAR(m->mesh.V.col(1).minCoeff(), 0.0, 1e-6);
    ASSERT_TRUE(m->meta.symmetry.has_value());
    EXPECT_GT(std::abs(m->meta.symmetry->normal.x()), 0.95);
    // Weights: non-negative, every row sums to 1.
    ASSERT_EQ(m->weights.rows(), m->mesh.num_vertices());
    for (int v = 0; v < m->weights.rows(); ++v) {
      double sum = 0.0;
      for (chimera::SkinWeights::InnerIterator it(m->weights, v); it; ++it) {
        EXPECT_GE(it.value(), 0.0);
        sum += it.value();
      }
      ASSERT_NEAR(sum, 1.0, 1e-4) << "vertex " << v;
    }
    // Every joint labelled; the main parts of the class present, each non-root part with a loop.
    for (const auto& jt : m->skeleton.joints) EXPECT_FALSE(jt.label.empty()) << jt.name;
    std::set<std::string> parts;
    size_t known_parts = 0;
    for (const auto& p : m->meta.parts) {
      parts.insert(p.label);
      EXPECT_FALSE(p.label.empty());
      known_parts += vocabulary.count(p.label);
      if (p.label != "torso") EXPECT_GE(p.boundary_loops.size(), 1u) << p.label;
      for (const auto& loop : p.boundary_loops) EXPECT_GE(loop.size(), 3u) << p.label;
    }
    EXPECT_GE(known_parts, 5u) << "most parts should use the shared vocabulary";
    EXPECT_TRUE(parts.count("torso"));
    EXPECT_TRUE(parts.count("hips"));
    EXPECT_TRUE(parts.count("head"));
    const std::string cls = c.cls;
    if (cls == "quadruped") {
      for (const char* l : {"foreleg.L", "foreleg.R", "hindleg.L", "hindleg.R"}) EXPECT_TRUE(parts.count(l)) << l;
    } else if (std::string(c.name) != "snoutx10k") {
      // snoutx10k's alpha-wrapped surface has genus 1 with the handle at its legs, so no single
      // loop cuts a leg off; its legs stay in the hips part (docs/INGEST.md, known limitations).
      for (const char* l : {"leg.L", "leg.R"}) EXPECT_TRUE(parts.count(l)) << l;
    }
    if (cls == "humanoid")
      for (const char* l : {"arm.L", "arm.R"}) EXPECT_TRUE(parts.count(l)) << l;
  }
}

void ShowListsJointsPartsAndSymmetry(const Ingested& in) {
  const json j = show(in, "Fox");
  ASSERT_TRUE(j.contains("joint_list"));
  EXPECT_EQ(j["joint_list"].size(), 24u);
  int labelled = 0;
  for (const auto& jt : j["joint_list"]) labelled += !jt["label"].get<std::string>().empty();
  EXPECT_EQ(labelled, 24);
  EXPECT_GE(j["parts"].size(), 6u);
  ASSERT_TRUE(j["symmetry"].is_object());
  EXPECT_EQ(j["class"], "quadruped");
  EXPECT_EQ(j["clips"], 3);
}

void UnriggedMeshesReportWhereTheirJointsLanded(const Ingested& in) {
  for (const char* name : {"man", "armadillo", "camel", "elephant", "dino"}) {
    SCOPED_TRACE(name);
    const json j = show(in, name);
    ASSERT_TRUE(j["report"].is_object());
    EXPECT_TRUE(j["report"]["autorigged"].get<bool>());
    const json& joints = j["report"]["embedded_joints"];
    ASSERT_GE(joints.size(), 15u);
    int inside = 0;
    for (const auto& jt : joints) inside += jt["inside"].get<bool>();
    EXPECT_EQ(inside, static_cast<int>(joints.size()));
  }
}

void SecondIngestIsANoOp(const Ingested& in) {
  ASSERT_EQ(in.result.exit_code, 0);
  const auto before = snapshot(in.repo);
  const RunResult r = chimera_run({"ingest", (kData / "fox/Fox.glb").string(), (kData / "dino/dino.off").string(),
                                   "--repo", in.repo.string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = parse_json(r, "ingest");
  ASSERT_EQ(j.size(), 2u);
  EXPECT_EQ(j[0]["status"], "unchanged");
  EXPECT_EQ(j[1]["status"], "unchanged");
  EXPECT_EQ(snapshot(in.repo), before);
}

TEST(IngestCli, AllTenCharactersMakeAValidLabelledRepository) {
  ScratchDir dir;
  Ingested in;
  in.repo = dir.path() / "repo";
  in.args = {"ingest"};
  for (const auto& c : kCharacters) in.args.push_back((kData / c.file).string());
  in.args.insert(in.args.end(), {"--repo", in.repo.string(), "--json"});
  in.result = chimera_run(in.args);
  ASSERT_EQ(in.result.exit_code, 0) << describe(in.args, in.result);
  {
    SCOPED_TRACE("AllTenCharactersIngest");
    AllTenCharactersIngest(in);
  }
  {
    SCOPED_TRACE("VerifyPasses");
    VerifyPasses(in);
  }
  {
    SCOPED_TRACE("ListShowsEveryEntry");
    ListShowsEveryEntry(in);
  }
  {
    SCOPED_TRACE("EntriesAreLabelledSolidsWithPartsAndSymmetry");
    EntriesAreLabelledSolidsWithPartsAndSymmetry(in);
  }
  {
    SCOPED_TRACE("ShowListsJointsPartsAndSymmetry");
    ShowListsJointsPartsAndSymmetry(in);
  }
  {
    SCOPED_TRACE("UnriggedMeshesReportWhereTheirJointsLanded");
    UnriggedMeshesReportWhereTheirJointsLanded(in);
  }
  {
    SCOPED_TRACE("SecondIngestIsANoOp");
    SecondIngestIsANoOp(in);
  }
}

// ---------------------------------------------------------------------------------------------
// Bad input: one line naming the file, exit 2, the repository unchanged.

class BadIngest : public ::testing::Test {
 protected:
  void SetUp() override {
    const RunResult r = chimera_run({"ingest", (kData / "rigged_figure/RiggedFigure.glb").string(), "--repo",
                                     repo().string(), "--quiet"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    before_ = snapshot(repo());
  }
  fs::path repo() const { return dir_.path() / "repo"; }
  void expect_refused(std::vector<std::string> args, const std::string& file, const std::string& word) {
    args.insert(args.begin(), "ingest");
    args.insert(args.end(), {"--repo", repo().string()});
    const RunResult r = chimera_run(args);
    EXPECT_EQ(r.exit_code, 2) << describe(args, r);
    const auto lines = r.err_lines();
    ASSERT_EQ(lines.size(), 1u) << describe(args, r);
    EXPECT_EQ(lines[0].rfind("chimera: error: " + file + ": ", 0), 0u) << lines[0];
    EXPECT_NE(lines[0].find(word), std::string::npos) << lines[0];
    EXPECT_EQ(snapshot(repo()), before_);
  }
  ScratchDir dir_;
  std::map<std::string, std::string> before_;
};

TEST_F(BadIngest, FileThatIsNotAModel) {
  const fs::path f = dir_.path() / "notes.glb";
  std::ofstream(f) << "these are my notes, not a model\n";
  expect_refused({f.string()}, f.string(), "glTF");
}

TEST_F(BadIngest, MeshWithNoVolume) {
  // A flat, closed-looking sheet: two triangles back to back enclose nothing.
  const fs::path f = dir_.path() / "flat.off";
  std::ofstream(f) << "OFF\n4 4 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n3 0 2 1\n3 0 3 2\n";
  expect_refused({f.string()}, f.string(), "volume");
}

TEST_F(BadIngest, ClassThatCannotBeEmbedded) {
  // A sphere has no limbs for any template.
  const fs::path f = dir_.path() / "ball.off";
  {
    std::ofstream o(f);
    const int n = 24, m = 12;
    o << "OFF\n" << (n * (m - 1) + 2) << " " << (2 * n * (m - 1)) << " 0\n";
    o << "0 0 1\n";
    for (int i = 1; i < m; ++i)
      for (int k = 0; k < n; ++k) {
        const double th = M_PI * i / m, ph = 2 * M_PI * k / n;
        o << std::sin(th) * std::cos(ph) << " " << std::sin(th) * std::sin(ph) << " " << std::cos(th) << "\n";
      }
    o << "0 0 -1\n";
    auto ring = [&](int i, int k) { return 1 + (i - 1) * n + (k % n); };
    for (int k = 0; k < n; ++k) o << "3 0 " << ring(1, k) << " " << ring(1, k + 1) << "\n";
    for (int i = 1; i + 1 < m; ++i)
      for (int k = 0; k < n; ++k) {
        o << "3 " << ring(i, k) << " " << ring(i + 1, k) << " " << ring(i + 1, k + 1) << "\n";
        o << "3 " << ring(i, k) << " " << ring(i + 1, k + 1) << " " << ring(i, k + 1) << "\n";
      }
    const int last = n * (m - 1) + 1;
    for (int k = 0; k < n; ++k) o << "3 " << last << " " << ring(m - 1, k + 1) << " " << ring(m - 1, k) << "\n";
  }
  expect_refused({f.string(), "--class", "quadruped"}, f.string(), "embed");
}

TEST_F(BadIngest, SkeletonOutsideTheMesh) {
  // The Fox with its skeleton (and so its bind pose) moved two body lengths away from the mesh.
  auto fox = chimera::io::load_model(kData / "fox/Fox.glb");
  ASSERT_TRUE(fox.ok());
  chimera::RiggedModel moved = *fox;
  const chimera::MatrixX3d V = moved.mesh.V;
  const double len = (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();
  chimera::transform_model(moved, 1.0, Eigen::Matrix3d::Identity(), Eigen::Vector3d(2 * len, 0, 0));
  moved.mesh.V = V;  // the surface stays, only the joints moved
  const fs::path f = dir_.path() / "fox_offset.glb";
  ASSERT_TRUE(chimera::io::save_model(moved, f).ok());
  expect_refused({f.string()}, f.string(), "outside");
}

TEST_F(BadIngest, UnknownClass) {
  expect_refused({(kData / "fox/Fox.glb").string(), "--class", "dragon"}, "dragon", "class");
}

// ---------------------------------------------------------------------------------------------
// SIGKILL during ingest, at several moments, then a rerun: the repository is valid each time and
// ends complete.

pid_t spawn(const std::vector<std::string>& argv) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, args[0], &fa, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  return rc == 0 ? pid : -1;
}

TEST(IngestKill, KilledIngestLeavesAValidRepositoryAndRerunCompletes) {
  ScratchDir dir;
  const fs::path repo = dir.path() / "repo";
  const std::vector<std::string> files = {(kData / "rigged_figure/RiggedFigure.glb").string(),
                                          (kData / "fox/Fox.glb").string(),
                                          (kData / "elephant/elephant.off").string(),
                                          (kData / "cesium_man/CesiumMan.glb").string()};
  std::vector<std::string> args{kExe, "ingest"};
  args.insert(args.end(), files.begin(), files.end());
  args.insert(args.end(), {"--repo", repo.string(), "--quiet"});
  int killed_running = 0;
  for (int delay_ms : {10, 40, 100, 150, 250, 400, 600, 900, 1600, 2500}) {
    SCOPED_TRACE("kill after " + std::to_string(delay_ms) + " ms");
    const pid_t pid = spawn(args);
    ASSERT_GT(pid, 0);
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == 0) {
      ::kill(pid, SIGKILL);
      ++killed_running;
    }
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    std::error_code ec;
    if (fs::exists(repo / "index.sqlite", ec)) {
      const RunResult v = chimera_run({"repo", "verify", "--repo", repo.string()});
      EXPECT_EQ(v.exit_code, 0) << v.out << v.err;
      // Nothing but the index, its journal and complete entries may remain.
      auto repository = chimera::repo::Repository::open(repo, false);
      ASSERT_TRUE(repository.ok());
      auto entries = repository->list();
      ASSERT_TRUE(entries.ok());
      for (const auto& e : fs::directory_iterator(repo)) {
        const std::string n = e.path().filename().string();
        if (n.rfind("index.sqlite", 0) == 0 || n == ".chimera-lock") continue;
        if (n == ".chimera-staging") {  // the staging folder, emptied by the open above
          EXPECT_TRUE(fs::is_empty(e.path())) << "files left in " << n;
          continue;
        }
        bool known = false;
        for (const auto& rec : *entries) known |= (n == rec.name + ".glb");
        EXPECT_TRUE(known) << "stray file " << n;
      }
    }
  }
  EXPECT_GE(killed_running, 3) << "the kills came too late to interrupt anything";
  const RunResult r = chimera_run(std::vector<std::string>(args.begin() + 1, args.end()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const RunResult v = chimera_run({"repo", "verify", "--repo", repo.string(), "--json"});
  ASSERT_EQ(v.exit_code, 0) << v.out << v.err;
  EXPECT_EQ(parse_json(v, "verify")["entries"], 4);
}

}  // namespace
