// SPDX-License-Identifier: GPL-3.0-or-later
// Every file of the bad-input corpus (tests/data/bad and the fuzzers' regressions in
// tests/data/bad/fuzz) through the library entry points the CLI and the studio use: each must be
// refused with one BadInput line, none may crash (this test runs under ASan/UBSan in
// scripts/sanitize), and the accepted/ files they derive from must load. The bad API bodies
// (tests/data/bad_api) go to a running studio instead: tests/studio/test_studio_limits.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "chimera/core/topology.hpp"
#include "chimera/io/load.hpp"

using namespace chimera;
namespace fs = std::filesystem;

namespace {

const fs::path kBad = fs::path(CHIMERA_TEST_DIR) / "data/bad";

std::vector<fs::path> files_in(const fs::path& dir) {
  std::vector<fs::path> out;
  if (!fs::is_directory(dir)) return out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    const std::string ext = e.path().extension().string();
    if (!e.is_regular_file() || name[0] == '.' || ext == ".txt" || ext == ".py") continue;
    out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

void expect_clean_refusal(const fs::path& f, const Error& e) {
  EXPECT_EQ(e.kind, ErrorKind::BadInput) << f.filename() << ": " << e.what();
  EXPECT_FALSE(e.message.empty()) << f.filename();
  EXPECT_EQ(e.what().find('\n'), std::string::npos) << f.filename() << ": " << e.what();
}

}  // namespace

TEST(BadCorpus, EveryModelFileIsRefusedCleanly) {
  std::vector<fs::path> files = files_in(kBad);
  const auto fuzz = files_in(kBad / "fuzz");
  files.insert(files.end(), fuzz.begin(), fuzz.end());
  ASSERT_GE(files.size(), 17u) << "the corpus lost files";
  int models = 0;
  for (const auto& f : files) {
    ++models;
    io::LoadOptions opts;
    opts.sibling_animations = false;
    auto r = io::load_model(f, opts);
    EXPECT_FALSE(r.ok()) << f << " was accepted";
    if (!r.ok()) expect_clean_refusal(f, r.error());
  }
  EXPECT_GE(models, 17);
}

TEST(BadCorpus, TheFilesTheyDeriveFromLoad) {
  // Without this the refusals above could all come from a broken reader.
  const auto files = files_in(kBad / "accepted");
  ASSERT_GE(files.size(), 4u);
  for (const auto& f : files) {
    auto r = io::load_model(f);
    ASSERT_TRUE(r.ok()) << f << ": " << r.error().what();
    if (f.extension() != ".bvh") EXPECT_GT(r->mesh.F.rows(), 0) << f;
  }
}

TEST(BadCorpus, FilesAboveTheSizeLimitAreRefusedBeforeReading) {
  const fs::path f = kBad / "accepted/skinned_tetrahedron.glb";
  io::LoadOptions opts;
  opts.max_file_bytes = fs::file_size(f) - 1;
  auto r = io::load_model(f, opts);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, ErrorKind::BadInput);
  EXPECT_NE(r.error().message.find("limit of " + std::to_string(opts.max_file_bytes)), std::string::npos)
      << r.error().message;
  opts.max_file_bytes = fs::file_size(f);
  EXPECT_TRUE(io::load_model(f, opts).ok());
}
