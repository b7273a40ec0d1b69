// SPDX-License-Identifier: GPL-3.0-or-later
// `chimera ingest --max-triangles`: an input above the limit is refused right after loading with
// one line naming the count and the limit, and leaves no repository behind.
#include <gtest/gtest.h>

#include "process.hpp"

using namespace chimera::test;

namespace {
const fs::path kMan = fs::path(CHIMERA_DATA_DIR) / "man/man.off";  // 34986 triangles
}

TEST(IngestLimit, RefusesAMeshAboveTheLimitNamingIt) {
  ScratchDir dir;
  const fs::path repo = dir / "repo";
  const RunResult r = chimera_run({"ingest", kMan.string(), "--repo", repo.string(), "--max-triangles", "30000"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  const auto lines = r.err_lines();
  ASSERT_EQ(lines.size(), 1u) << r.err;
  EXPECT_EQ(lines[0].rfind("chimera: error: " + kMan.string() + ": ", 0), 0u) << lines[0];
  EXPECT_NE(lines[0].find("34986"), std::string::npos) << lines[0];
  EXPECT_NE(lines[0].find("30000"), std::string::npos) << lines[0];
  EXPECT_NE(lines[0].find("--max-triangles"), std::string::npos) << lines[0];
  EXPECT_FALSE(fs::exists(repo)) << "a refused first ingest created the repository";
}

TEST(IngestLimit, DefaultLimitIsShownAndNegativeIsRejected) {
  const RunResult help = chimera_run({"ingest", "--help"});
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("--max-triangles"), std::string::npos);
  EXPECT_NE(help.out.find("4000000"), std::string::npos) << help.out;
  ScratchDir dir;
  const RunResult r = chimera_run({"ingest", kMan.string(), "--repo", (dir / "repo").string(), "--max-triangles", "-5"});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_FALSE(fs::exists(dir / "repo"));
}
