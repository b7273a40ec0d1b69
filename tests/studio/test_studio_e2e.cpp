// SPDX-License-Identifier: GPL-3.0-or-later
// Runs the browser end-to-end test (tests/studio/e2e.mjs: headless Debian chromium driven by
// playwright-core from web/node_modules) and checks its report. Screenshots go to tests/artifacts/.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <cstdlib>
#include <set>

#include "../cli/process.hpp"
#include "../shared/external_tool.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const fs::path kTests = CHIMERA_TEST_DIR;
const fs::path kWebDir = kTests / ".." / "web";


std::string browser() {
  const char* v = std::getenv("CHIMERA_CHROMIUM");
  return v ? v : "/usr/bin/chromium";
}

std::string missing_tools() {
  if (!chimera::test::on_path("node")) return "node is not on PATH";
  if (::access(browser().c_str(), X_OK) != 0) return browser() + " is missing (scripts/bootstrap installs chromium)";
  for (const char* pkg : {"playwright-core", "three"})
    if (!fs::exists(kWebDir / "node_modules" / pkg / "package.json"))
      return std::string("web/node_modules/") + pkg + " is missing (scripts/bootstrap runs npm ci in web/)";
  return "";
}

}  // namespace

TEST(StudioBrowser, RepositoryUploadPickCreatureClipSkeletonParts) {
  CHIMERA_REQUIRE_TOOL(missing_tools());
  const std::vector<std::string> argv = {"node",  (kTests / "studio" / "e2e.mjs").string(),
                                         "--exe", CHIMERA_EXE,
                                         "--data", CHIMERA_DATA_DIR,
                                         "--web", kWebDir.string(),
                                         "--out", (kTests / "artifacts").string(),
                                         "--browser", browser(),
                                         "--slowdown", std::to_string(CHIMERA_TEST_SLOWDOWN)};
  const auto r = chimera::test::run(argv);
  const std::string log = chimera::test::describe(argv, r);
  json report = json::parse(r.out, nullptr, false);
  ASSERT_TRUE(report.is_object()) << log;
  EXPECT_EQ(r.exit_code, 0) << log;
  EXPECT_TRUE(report.value("ok", false)) << report.dump(1);
  // Every check ran, not only the first few.
  std::set<std::string> names;
  for (const auto& c : report["checks"]) {
    names.insert(c.value("name", ""));
    EXPECT_TRUE(c.value("ok", false)) << c.dump();
  }
  for (const char* n : {"thumbnails non-blank", "pick survives a reload", "clip plays (frames differ)", "skeleton shows",
                        "parts colour the surface", "no foreign requests", "12 suggestions", "suggestions non-blank",
                        "selection survives a reload", "lineage: generation 2 descends from the two selected",
                        "lineage tree shows 2 generations", "suggestion opens as a creature",
                        "motion: trot job done, its clip first and playing", "motion: the trot plays (frames differ)"})
    EXPECT_TRUE(names.count(n)) << "missing check: " << n << "\n" << report.dump(1);
  for (const char* n : {"derived type follows the pins", "dragging moves the pin", "fabricate job done",
                        "3MF is a zip with a 3D model", "3MF shells are closed, oriented, with volume"})
    EXPECT_TRUE(names.count(n)) << "missing check: " << n << "\n" << report.dump(1);
  EXPECT_TRUE(fs::exists(kTests / "artifacts" / "studio_repository.png"));
  EXPECT_TRUE(fs::exists(kTests / "artifacts" / "studio_evolution.png"));
}
