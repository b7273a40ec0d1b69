// SPDX-License-Identifier: GPL-3.0-or-later
// Issue 16's data-loss sequence, as a new user meets it: a folder of the user's own models given as
// a repository to `ingest` and `serve`, a repository whose index was lost or damaged. Every user
// file must still be there, byte for byte (SHA-256), after each command.
#include <gtest/gtest.h>

#include <csignal>
#include <nlohmann/json.hpp>

#include "process.hpp"

using chimera::test::chimera_run;
using chimera::test::describe;
using chimera::test::RunResult;
using chimera::test::ScratchDir;
using chimera::test::snapshot;
namespace fs = std::filesystem;

namespace {

const fs::path kData = CHIMERA_DATA_DIR;

// The user's folder: two characters copied in under their own names.
fs::path user_models(const ScratchDir& d) {
  const fs::path models = d / "models";
  fs::create_directories(models);
  fs::copy_file(kData / "fox/Fox.glb", models / "my_fox.glb");
  fs::copy_file(kData / "cesium_man/CesiumMan.glb", models / "hero.glb");
  return models;
}

// Every file of `before` is in `after` with the same bytes.
void expect_all_kept(const std::map<std::string, std::string>& before, const std::map<std::string, std::string>& after) {
  for (const auto& [file, hash] : before) {
    auto it = after.find(file);
    ASSERT_NE(it, after.end()) << file << " is gone";
    EXPECT_EQ(it->second, hash) << file << " was changed";
  }
}

// One line on stderr, "chimera: error: DIR: ...", exit 2, and the line says `words`.
void expect_refused(const std::vector<std::string>& args, const RunResult& r, const fs::path& dir,
                    const std::vector<std::string>& words) {
  EXPECT_EQ(r.exit_code, 2) << describe(args, r);
  const auto lines = r.err_lines();
  ASSERT_EQ(lines.size(), 1u) << describe(args, r);
  const std::string head = "chimera: error: " + dir.string() + ": ";
  ASSERT_EQ(lines[0].rfind(head, 0), 0u) << lines[0];
  for (const auto& w : words) EXPECT_NE(lines[0].find(w, head.size()), std::string::npos) << lines[0];
}

}  // namespace

TEST(RepoSafety, IngestIntoAFolderOfUserModelsRefusesAndKeepsEveryByte) {
  ScratchDir d;
  const fs::path models = user_models(d);
  const auto before = snapshot(models);
  const std::vector<std::string> args = {"ingest", (kData / "rigged_figure/RiggedFigure.glb").string(), "--repo",
                                         models.string(), "--quiet"};
  const RunResult r = chimera_run(args);
  expect_refused(args, r, models, {"not a chimera repository", "new folder", "chimera repo init", "--adopt"});
  EXPECT_EQ(snapshot(models), before);  // byte-identical: nothing added, nothing removed
}

TEST(RepoSafety, ServeOnAFolderOfUserModelsRefusesAndKeepsEveryByte) {
  ScratchDir d;
  const fs::path models = user_models(d);
  const auto before = snapshot(models);
  const std::vector<std::string> args = {"serve", "--repo", models.string(), "--port", "0"};
  const RunResult r = chimera_run(args);
  expect_refused(args, r, models, {"not a chimera repository", "chimera repo init"});
  EXPECT_EQ(snapshot(models), before);
}

TEST(RepoSafety, InitAdoptMakesEntriesOfTheModelsAndLeavesTheirFilesAlone) {
  ScratchDir d;
  const fs::path models = user_models(d);
  const auto before = snapshot(models);
  const std::vector<std::string> init = {"repo", "init", models.string(), "--adopt", "--json"};
  const RunResult r = chimera_run(init);
  ASSERT_EQ(r.exit_code, 0) << describe(init, r);
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["ingested"].size(), 2u) << r.out;
  for (const auto& e : j["ingested"]) EXPECT_EQ(e["status"], "added") << e.dump();
  expect_all_kept(before, snapshot(models));
  // The entries got names of their own: the user's my_fox.glb is not overwritten by entry my_fox.
  const RunResult list = chimera_run({"repo", "list", "--repo", models.string(), "--json"});
  ASSERT_EQ(list.exit_code, 0) << list.err;
  std::set<std::string> names;
  for (const auto& e : nlohmann::json::parse(list.out)) names.insert(e["name"].get<std::string>());
  EXPECT_EQ(names, (std::set<std::string>{"hero-2", "my_fox-2"}));
  // Then the sequence of the issue works, and still keeps both files.
  const RunResult ing = chimera_run({"ingest", (kData / "rigged_figure/RiggedFigure.glb").string(), "--repo",
                                     models.string(), "--quiet"});
  ASSERT_EQ(ing.exit_code, 0) << ing.err;
  expect_all_kept(before, snapshot(models));
  const RunResult v = chimera_run({"repo", "verify", "--repo", models.string()});
  EXPECT_EQ(v.exit_code, 0) << v.out << v.err;
  // A second adopt changes nothing.
  const auto after = snapshot(models);
  const RunResult again = chimera_run({"repo", "init", models.string(), "--adopt", "--json"});
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(nlohmann::json::parse(again.out)["ingested"][0]["status"], "unchanged");
  EXPECT_EQ(snapshot(models), after);
}

TEST(RepoSafety, InitWithoutAdoptOnAFolderOfUserModelsRefuses) {
  ScratchDir d;
  const fs::path models = user_models(d);
  const auto before = snapshot(models);
  const std::vector<std::string> args = {"repo", "init", models.string()};
  expect_refused(args, chimera_run(args), models, {"not empty", "--adopt"});
  EXPECT_EQ(snapshot(models), before);
}

TEST(RepoSafety, LostAndCorruptIndexAreNamedNotRepairedByDeleting) {
  ScratchDir d;
  const fs::path repo = d / "repo";
  const RunResult in = chimera_run({"ingest", (kData / "rigged_figure/RiggedFigure.glb").string(),
                                    (kData / "fox/Fox.glb").string(), "--repo", repo.string(), "--quiet"});
  ASSERT_EQ(in.exit_code, 0) << in.err;
  fs::copy_file(kData / "cesium_man/CesiumMan.glb", repo / "hero.glb");  // a user's file beside them
  const auto entries = snapshot(repo);

  // Lost: every command refuses and names `repo reindex`; nothing is deleted.
  fs::remove(repo / "index.sqlite");
  auto before = snapshot(repo);
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"ingest", (kData / "dino/dino.off").string(), "--repo", repo.string(), "--quiet"},
        std::vector<std::string>{"repo", "verify", "--repo", repo.string()},
        std::vector<std::string>{"serve", "--repo", repo.string(), "--port", "0"}}) {
    expect_refused(args, chimera_run(args), repo, {"index", "chimera repo reindex"});
    EXPECT_EQ(snapshot(repo), before);
  }
  const RunResult re = chimera_run({"repo", "reindex", repo.string(), "--json"});
  ASSERT_EQ(re.exit_code, 0) << re.err;
  const auto rj = nlohmann::json::parse(re.out);
  EXPECT_EQ(rj["indexed"], nlohmann::json::array({"Fox", "RiggedFigure"}));
  EXPECT_EQ(rj["skipped"], nlohmann::json::array({"hero.glb"}));
  RunResult v = chimera_run({"repo", "verify", "--repo", repo.string()});
  EXPECT_EQ(v.exit_code, 0) << v.out << v.err;
  // Ingesting a source already indexed still does nothing: the source hash came back.
  const RunResult same = chimera_run({"ingest", (kData / "fox/Fox.glb").string(), "--repo", repo.string(), "--json"});
  ASSERT_EQ(same.exit_code, 0) << same.err;
  EXPECT_EQ(nlohmann::json::parse(same.out)[0]["status"], "unchanged");

  // Corrupt: verify names it and exits 2; reindex moves it aside (kept) and rebuilds.
  std::ofstream(repo / "index.sqlite", std::ios::binary | std::ios::trunc) << std::string(4096, 'x');
  before = snapshot(repo);
  const std::vector<std::string> verify = {"repo", "verify", "--repo", repo.string()};
  v = chimera_run(verify);
  EXPECT_EQ(v.exit_code, 2) << describe(verify, v);
  ASSERT_EQ(v.err_lines().size(), 1u) << v.err;
  EXPECT_NE(v.err.find("corrupt"), std::string::npos) << v.err;
  EXPECT_EQ(snapshot(repo), before);
  const RunResult re2 = chimera_run({"repo", "reindex", repo.string(), "--json"});
  ASSERT_EQ(re2.exit_code, 0) << re2.err;
  const fs::path aside = nlohmann::json::parse(re2.out)["moved_aside"].get<std::string>();
  EXPECT_EQ(chimera::sha256_files({aside}).value(), before.at("index.sqlite"));
  v = chimera_run(verify);
  EXPECT_EQ(v.exit_code, 0) << v.out << v.err;
  for (const auto& [file, hash] : entries)
    if (file.find(".glb") != std::string::npos) EXPECT_EQ(snapshot(repo).at(file), hash) << file;
}
