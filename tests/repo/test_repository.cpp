// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "chimera/core/hash.hpp"
#include "chimera/core/skeleton.hpp"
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

struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() / ("chimera-repo-" + std::to_string(::getpid()) + "-" +
                                        std::to_string(reinterpret_cast<uintptr_t>(this) % 100000));
    fs::remove_all(path);
  }
  ~TempDir() { fs::remove_all(path); }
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

TEST(Repository, ReopenRemovesDebrisOfAnInterruptedWrite) {
  TempDir t;
  {
    auto rp = std::move(repo::Repository::open(t.path, true).value());
    ASSERT_TRUE(rp.add(rigged_cube(), record("cube", sha256_hex("a"))).ok());
  }
  // What a kill between rename and commit, or during the temporary write, leaves behind.
  fs::copy_file(t.path / "cube.glb", t.path / "ghost.glb");
  std::ofstream(t.path / ".half.glb.tmp-123-4") << "partial";
  auto rp = std::move(repo::Repository::open(t.path, false).value());
  EXPECT_FALSE(fs::exists(t.path / "ghost.glb"));
  EXPECT_FALSE(fs::exists(t.path / ".half.glb.tmp-123-4"));
  EXPECT_TRUE(fs::exists(t.path / "cube.glb"));
  EXPECT_TRUE(rp.verify()->ok());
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
