// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>

#include <sqlite3.h>
#include <unistd.h>
#include <cstdlib>

#include "chimera/core/hash.hpp"
#include "chimera/core/skeleton.hpp"
#include "chimera/io/load.hpp"
#include "chimera/io/save.hpp"
#include "chimera/repo/entry_record.hpp"
#include "chimera/repo/folder_state.hpp"
#include "chimera/repo/repository.hpp"

using namespace chimera;
namespace fs = std::filesystem;

namespace {

// A closed, outward-oriented cube rigged to two joints, weights split by height.
RiggedModel rigged_cube() {
  RiggedModel m;
  m.mesh.V.resize(8, 3);
  m.mesh.V << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1;
  m.mesh.F.resize(12, 3);
  m.mesh.F << 0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4, 1, 2, 6, 1, 6, 5, 2, 3, 7, 2, 7, 6, 3, 0, 4, 3, 4,
      7;
  Joint root{"root", -1, "torso", {}, {}};
  Joint top{"top", 0, "head", {}, {}};
  top.rest.t = Eigen::Vector3d(0, 1, 0);
  m.skeleton.joints = {root, top};
  rebind_to_rest(m.skeleton);
  std::vector<std::vector<Influence>> inf(8);
  for (int v = 0; v < 8; ++v) {
    const double y = m.mesh.V(v, 1);
    inf[v] = {{0, 1.0 - 0.5 * y}, {1, 0.5 * y}};
  }
  m.weights = make_weights(8, 2, inf);
  return m;
}

repo::EntryRecord record(const std::string& name, const std::string& hash) {
  repo::EntryRecord r;
  r.name = name;
  r.character_class = "humanoid";
  r.source_file = "cube.off";
  r.source_hash = hash;
  repo::PartRecord head;
  head.label = "head";
  head.joint_chain = {"top"};
  head.loop_sizes = {4};
  head.area = 1.0;
  r.parts.push_back(head);
  SymmetryPlane p;
  p.normal = Eigen::Vector3d::UnitX();
  p.offset = 0.5;
  p.error = 0.001;
  r.symmetry = p;
  return r;
}

// A fresh folder name per test (mkdtemp), not yet created: the tests decide what is there.
struct TempDir {
  fs::path path;
  fs::path parent;
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "chimera-repo-XXXXXX").string();
    parent = ::mkdtemp(tmpl.data());
    path = parent / "repo";
  }
  ~TempDir() { fs::remove_all(parent); }
};

}  // namespace

TEST(Repository, OpenWithoutCreateFailsOnMissingIndex) {
  TempDir t;
  auto r = repo::Repository::open(t.path, false);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, ErrorKind::BadInput);
  EXPECT_FALSE(fs::exists(t.path));  // a failed open creates nothing
}

TEST(Repository, AddListFindRemove) {
  TempDir t;
  auto r = repo::Repository::open(t.path, true);
  ASSERT_TRUE(r.ok()) << r.error().what();
  auto& rp = r.value();
  ASSERT_TRUE(rp.add(rigged_cube(), record("cube", sha256_hex("a"))).ok());
  EXPECT_TRUE(fs::exists(t.path / "cube.glb"));

  auto all = rp.list();
  ASSERT_TRUE(all.ok());
  ASSERT_EQ(all->size(), 1u);
  const auto& e = all->front();
  EXPECT_EQ(e.vertices, 8);
  EXPECT_EQ(e.triangles, 12);
  EXPECT_EQ(e.joints, 2);
  ASSERT_EQ(e.parts.size(), 1u);
  EXPECT_EQ(e.parts[0].joint_chain, std::vector<std::string>{"top"});
  ASSERT_TRUE(e.symmetry.has_value());
  EXPECT_DOUBLE_EQ(e.symmetry->offset, 0.5);

  auto by_hash = rp.find_by_source_hash(sha256_hex("a"));
  ASSERT_TRUE(by_hash.ok());
  ASSERT_TRUE(by_hash->has_value());
  EXPECT_EQ((*by_hash)->name, "cube");

  auto loaded = rp.load("cube");
  ASSERT_TRUE(loaded.ok()) << loaded.error().what();
  EXPECT_EQ(loaded->skeleton.joints[1].label, "head");

  auto v = rp.verify();
  ASSERT_TRUE(v.ok());
  EXPECT_TRUE(v->ok()) << v->problems.front().problem;

  ASSERT_TRUE(rp.remove("cube").ok());
  EXPECT_FALSE(fs::exists(t.path / "cube.glb"));
  EXPECT_TRUE(rp.list()->empty());
  EXPECT_FALSE(rp.remove("cube").ok());
}

TEST(Repository, DuplicateNameIsRejectedAndChangesNothing) {
  TempDir t;
  auto rp = std::move(repo::Repository::open(t.path, true).value());
  ASSERT_TRUE(rp.add(rigged_cube(), record("cube", sha256_hex("a"))).ok());
  const auto before = sha256_files({t.path / "cube.glb"}).value();
  RiggedModel other = rigged_cube();
  other.mesh.V *= 2.0;
  auto s = rp.add(other, record("cube", sha256_hex("b")));
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(sha256_files({t.path / "cube.glb"}).value(), before);
  EXPECT_EQ(rp.list()->size(), 1u);
}

// Every regular file below `dir` (relative path -> SHA-256 of its bytes).
std::map<std::string, std::string> tree_hashes(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out[fs::relative(e.path(), dir).string()] = sha256_files({e.path()}).value();
  return out;
}

void write_bytes(const fs::path& p, const std::string& bytes) { std::ofstream(p, std::ios::binary) << bytes; }

// Runs one statement on the index, as another program (or an interrupted chimera) would.
void index_sql(const fs::path& repo, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((repo / "index.sqlite").c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
  sqlite3_close(db);
}

TEST(Repository, ReopenKeepsEveryFileItDidNotWrite) {
  TempDir t;
  {
    auto rp = std::move(repo::Repository::open(t.path, true).value());
    ASSERT_TRUE(rp.add(rigged_cube(), record("cube", sha256_hex("a"))).ok());
  }
  // A user's models and notes beside the entries, and a file that only looks like debris (an
  // older chimera's temporary name, which other programs may use too).
  fs::copy_file(t.path / "cube.glb", t.path / "my_copy.glb");
  write_bytes(t.path / "hero.glb", "glTF user bytes");
  write_bytes(t.path / "notes.txt", "mine");
  write_bytes(t.path / ".half.glb.tmp-123-4", "partial");
  const auto before = tree_hashes(t.path);
  auto rp = std::move(repo::Repository::open(t.path, false).value());
  EXPECT_TRUE(rp.verify()->ok());
  auto after = tree_hashes(t.path);
  for (const auto& [file, hash] : before) {
    if (file.rfind("index.sqlite", 0) == 0) continue;  // the repository's own index
    ASSERT_TRUE(after.count(file)) << file << " was removed";
    EXPECT_EQ(after[file], hash) << file << " was changed";
  }
}

TEST(Repository, ReopenRemovesOnlyTheDebrisOfItsOwnInterruptedWrites) {
  TempDir t;
  {
    auto rp = std::move(repo::Repository::open(t.path, true).value());
    ASSERT_TRUE(rp.add(rigged_cube(), record("cube", sha256_hex("a"))).ok());
  }
  // What a kill leaves: a staged glb, a temporary sibling of our pattern, a renamed file whose
  // pending row is still there (killed before COMMIT); and a pending row whose file is not the
  // one recorded (somebody else's since), which must stay.
  fs::create_directories(t.path / ".chimera-staging");
  write_bytes(t.path / ".chimera-staging" / "half.glb", "partial");
  write_bytes(t.path / ".half.glb.chimera.tmp-123-4", "partial");
  fs::copy_file(t.path / "cube.glb", t.path / "ghost.glb");
  write_bytes(t.path / "other.glb", "not what was recorded");
  index_sql(t.path, "INSERT INTO pending(file, glb_hash) VALUES('ghost.glb', '" +
                        sha256_files({t.path / "ghost.glb"}).value() + "'), ('other.glb', '" + sha256_hex("x") + "')");
  auto rp = std::move(repo::Repository::open(t.path, false).value());
  EXPECT_FALSE(fs::exists(t.path / "ghost.glb"));
  EXPECT_FALSE(fs::exists(t.path / ".half.glb.chimera.tmp-123-4"));
  EXPECT_FALSE(fs::exists(t.path / ".chimera-staging" / "half.glb"));
  EXPECT_TRUE(fs::exists(t.path / "other.glb"));
  EXPECT_TRUE(fs::exists(t.path / "cube.glb"));
  EXPECT_TRUE(rp.verify()->ok());
}

TEST(Repository, RefusesAFolderOfSomebodysFilesAndLeavesItByteIdentical) {
  TempDir t;
  fs::create_directories(t.path);
  write_bytes(t.path / "my_fox.glb", "glTF fox");
  write_bytes(t.path / "hero.glb", "glTF hero");
  const auto before = tree_hashes(t.path);
  for (bool create : {true, false}) {
    auto r = repo::Repository::open(t.path, create);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().kind, ErrorKind::BadInput);
    if (create) EXPECT_NE(r.error().message.find("repo init"), std::string::npos) << r.error().message;
  }
  auto i = repo::Repository::init(t.path, false);
  ASSERT_FALSE(i.ok());
  EXPECT_NE(i.error().message.find("--adopt"), std::string::npos) << i.error().message;
  EXPECT_EQ(tree_hashes(t.path), before);  // no index, no lock file, nothing
}

TEST(Repository, InitAdoptKeepsTheFilesAndNeverWritesOverThem) {
  TempDir t;
  fs::create_directories(t.path);
  write_bytes(t.path / "cube.glb", "the user's own cube.glb");
  const auto before = tree_hashes(t.path);
  auto r = repo::Repository::init(t.path, true);
  ASSERT_TRUE(r.ok()) << r.error().what();
  EXPECT_FALSE(r->add(rigged_cube(), record("cube", sha256_hex("a"))).ok());  // NAME.glb is not ours
  ASSERT_TRUE(r->add(rigged_cube(), record("cube-2", sha256_hex("a"))).ok());
  EXPECT_EQ(sha256_files({t.path / "cube.glb"}).value(), before.at("cube.glb"));
  EXPECT_TRUE(r->verify()->ok());
}

TEST(Repository, LostIndexIsRefusedThenRebuiltFromTheEntries) {
  TempDir t;
  repo::EntryRecord original;
  {
    // A model whose metadata holds what ingest writes (a part with its loop, a symmetry plane), and
    // its record made from it as `chimera ingest` does.
    RiggedModel m = rigged_cube();
    m.meta.source_file = "cube.off";
    m.meta.parts.push_back(Part{"head", {1}, {2, 3}, {{4, 5, 6, 7}}});
    SymmetryPlane plane;
    plane.offset = 0.5;
    m.meta.symmetry = plane;
    auto rp = std::move(repo::Repository::open(t.path, true).value());
    for (const char* name : {"cube", "cube2"}) {
      const EntryProvenance p{name, sha256_hex(name), 1.5, R"({"load":0.5})", R"({"frame":"y-up"})"};
      ASSERT_TRUE(rp.add(m, repo::entry_record(m, p)).ok());
    }
    original = *rp.find("cube").value();
    ASSERT_EQ(original.parts.size(), 1u);
  }
  fs::remove(t.path / "index.sqlite");
  write_bytes(t.path / "user.glb", "glTF not an entry");
  const auto before = tree_hashes(t.path);
  for (bool create : {true, false}) {
    auto r = repo::Repository::open(t.path, create);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("repo reindex"), std::string::npos) << r.error().message;
  }
  EXPECT_EQ(tree_hashes(t.path), before);
  auto rep = repo::Repository::reindex(t.path);
  ASSERT_TRUE(rep.ok()) << rep.error().what();
  EXPECT_EQ(rep->indexed, (std::vector<std::string>{"cube", "cube2"}));
  EXPECT_EQ(rep->skipped, std::vector<std::string>{"user.glb"});
  auto rp = std::move(repo::Repository::open(t.path, false).value());
  EXPECT_TRUE(rp.verify()->ok());
  const auto again = *rp.find("cube").value();
  EXPECT_EQ(again.source_hash, original.source_hash);
  EXPECT_EQ(again.glb_hash, original.glb_hash);
  EXPECT_EQ(again.vertices, original.vertices);
  EXPECT_EQ(again.source_file, original.source_file);
  EXPECT_EQ(again.timings_json, original.timings_json);
  EXPECT_EQ(again.report_json, original.report_json);
  EXPECT_DOUBLE_EQ(again.ingest_seconds, original.ingest_seconds);
  ASSERT_EQ(again.parts.size(), original.parts.size());
  EXPECT_EQ(again.parts[0].joint_chain, original.parts[0].joint_chain);
  EXPECT_EQ(again.parts[0].loop_sizes, original.parts[0].loop_sizes);
  EXPECT_DOUBLE_EQ(again.parts[0].area, original.parts[0].area);
  ASSERT_TRUE(again.symmetry.has_value());
  EXPECT_DOUBLE_EQ(again.symmetry->offset, original.symmetry->offset);
  for (const auto& [file, hash] : before) EXPECT_EQ(tree_hashes(t.path).at(file), hash) << file;
}

TEST(Repository, CorruptIndexIsNamedAndMovedAsideNotDeleted) {
  TempDir t;
  {
    auto rp = std::move(repo::Repository::open(t.path, true).value());
    ASSERT_TRUE(rp.add(rigged_cube(), record("cube", sha256_hex("a"))).ok());
  }
  const std::string garbage(8192, 'z');
  write_bytes(t.path / "index.sqlite", garbage);
  const auto glb = sha256_files({t.path / "cube.glb"}).value();
  auto r = repo::Repository::open(t.path, false);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("corrupt"), std::string::npos) << r.error().message;
  EXPECT_EQ(sha256_files({t.path / "cube.glb"}).value(), glb);
  auto rep = repo::Repository::reindex(t.path);
  ASSERT_TRUE(rep.ok()) << rep.error().what();
  ASSERT_FALSE(rep->moved_aside.empty());
  EXPECT_EQ(sha256_files({rep->moved_aside}).value(), sha256_hex(garbage));
  auto rp = std::move(repo::Repository::open(t.path, false).value());
  EXPECT_EQ(rp.list()->size(), 1u);
  EXPECT_TRUE(rp.verify()->ok());
}

TEST(Repository, ForeignIndexIsNeitherOpenedNorReplaced) {
  TempDir t;
  fs::create_directories(t.path);
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((t.path / "index.sqlite").c_str(), &db), SQLITE_OK);
  sqlite3_exec(db, "CREATE TABLE photos(id INTEGER)", nullptr, nullptr, nullptr);
  sqlite3_close(db);
  const auto before = tree_hashes(t.path);
  auto r = repo::Repository::open(t.path, true);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("not a chimera"), std::string::npos) << r.error().message;
  EXPECT_FALSE(repo::Repository::reindex(t.path).ok());
  auto after = tree_hashes(t.path);
  after.erase(".chimera-lock");  // the lock reindex takes is the one file it may leave
  EXPECT_EQ(after, before);
}

TEST(Repository, VerifyDetectsATamperedFile) {
  TempDir t;
  auto rp = std::move(repo::Repository::open(t.path, true).value());
  ASSERT_TRUE(rp.add(rigged_cube(), record("cube", sha256_hex("a"))).ok());
  std::ofstream(t.path / "cube.glb", std::ios::app) << "x";
  auto v = rp.verify();
  ASSERT_TRUE(v.ok());
  ASSERT_EQ(v->problems.size(), 1u);
  EXPECT_NE(v->problems[0].problem.find("hash"), std::string::npos);
}

TEST(Repository, RejectsUnsafeNames) {
  EXPECT_FALSE(repo::Repository::valid_name("../x"));
  EXPECT_FALSE(repo::Repository::valid_name(".hidden"));
  EXPECT_FALSE(repo::Repository::valid_name("a/b"));
  EXPECT_FALSE(repo::Repository::valid_name(""));
  EXPECT_TRUE(repo::Repository::valid_name("cesium_man-2"));
}

TEST(Hash, Sha256KnownVector) {
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(Repository, OnlyTheRepositoryWritesAnEntryRecord) {
  // A model loaded from an entry file keeps Metadata::entry in memory; written anywhere else (an
  // animate or evolve output), it must not pass for that entry, or reindex would take it for one.
  TempDir t;
  fs::create_directories(t.parent / "out");
  RiggedModel m = rigged_cube();
  m.meta.entry = EntryProvenance{"cube", sha256_hex("a"), 1.0, "{}", "{}"};
  ASSERT_TRUE(io::save_model(m, t.parent / "out" / "cube.glb").ok());
  EXPECT_FALSE(repo::is_entry_file(t.parent / "out" / "cube.glb"));
  auto back = io::load_model(t.parent / "out" / "cube.glb");
  ASSERT_TRUE(back.ok()) << back.error().what();
  EXPECT_FALSE(back->meta.entry.has_value());
  io::SaveOptions so;
  so.entry_record = true;
  ASSERT_TRUE(io::save_model(m, t.parent / "out" / "cube.glb", so).ok());
  EXPECT_TRUE(repo::is_entry_file(t.parent / "out" / "cube.glb"));
  // And an entry's own file, read back through the repository, no longer carries it.
  auto rp = std::move(repo::Repository::open(t.path, true).value());
  ASSERT_TRUE(rp.add(rigged_cube(), record("cube", sha256_hex("a"))).ok());
  EXPECT_TRUE(repo::is_entry_file(t.path / "cube.glb"));
  EXPECT_FALSE(rp.load("cube")->meta.entry.has_value());
}
