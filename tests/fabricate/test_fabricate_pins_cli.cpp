// SPDX-License-Identifier: GPL-3.0-or-later
// chimera fabricate --pins on the ingested Fox: pins around the tail make it a ball (its Survey
// motion alone makes a hinge), --joint still wins over pins, and bad pins files fail with one line.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "../cli/process.hpp"
#include "chimera/ingest/ingest_character.hpp"
#include "chimera/io/load.hpp"
#include "chimera/io/save.hpp"

using namespace chimera;
using chimera::test::chimera_run;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {
fs::path ingested_fox(const chimera::test::ScratchDir& dir) {
  auto loaded = io::load_model(fs::path(CHIMERA_DATA_DIR) / "fox/Fox.glb");
  EXPECT_TRUE(loaded.ok());
  auto in = ingest_character(*loaded);
  EXPECT_TRUE(in.ok());
  const fs::path p = dir / "Fox.glb";
  EXPECT_TRUE(io::save_model(in->model, p).ok());
  return p;
}

json joint(const json& report, const std::string& name) {
  for (const auto& j : report["joints"])
    if (j["name"] == name) return j;
  return json();
}

fs::path write(const fs::path& p, const std::string& text) {
  std::ofstream(p) << text;
  return p;
}
}  // namespace

TEST(FabricatePinsCli, PinsMakeTheTailABallAndJointWins) {
  chimera::test::ScratchDir dir;
  const fs::path fox = ingested_fox(dir);
  const fs::path pins = write(dir / "pins.json", R"({"b_Tail01_012": [[0, 0.5, -1], [0.7, 0, -1], [-0.7, 0, -1]]})");
  const std::vector<std::string> base = {"fabricate", fox.string(), "--clip", "Survey", "--height-mm", "160", "--json"};
  auto with = [&](std::vector<std::string> extra, const std::string& out) {
    std::vector<std::string> a = base;
    a.insert(a.end(), {"--out", (dir / out).string()});
    a.insert(a.end(), extra.begin(), extra.end());
    return chimera_run(a);
  };
  auto pinned = with({"--pins", pins.string()}, "pinned");
  ASSERT_EQ(pinned.exit_code, 0) << pinned.err;
  const json rep = json::parse(pinned.out);
  const json tail = joint(rep, "b_Tail01_012");
  EXPECT_EQ(tail["type"], "ball");
  EXPECT_EQ(tail["type_from"], "pins");
  ASSERT_EQ(tail["rotation_limits"].size(), 1u);
  EXPECT_GT(tail["rotation_limits"][0]["max_deg"].get<double>(), 20.0);
  ASSERT_EQ(tail["pins_model_frame"].size(), 3u);
  EXPECT_NEAR(tail["pins_model_frame"][0][1].get<double>(), 0.5 / std::sqrt(1.25), 1e-9);  // normalized
  EXPECT_EQ(json::parse(chimera::test::read_text(dir / "pinned" / "report.json")), rep);
  // Without pins the tail's one-axis wag makes a hinge; with --joint as well, --joint decides.
  auto both = with({"--pins", pins.string(), "--joint", "b_Tail01_012=hinge"}, "both");
  ASSERT_EQ(both.exit_code, 0) << both.err;
  const json t2 = joint(json::parse(both.out), "b_Tail01_012");
  EXPECT_EQ(t2["type"], "hinge");
  EXPECT_EQ(t2["type_from"], "--joint");
}

TEST(FabricatePinsCli, BadPinsFailWithOneLine) {
  chimera::test::ScratchDir dir;
  const fs::path fox = ingested_fox(dir);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"{not json", "not JSON"},
      {R"([[1, 0, 0]])", "wants"},
      {R"({"b_Tail01_012": [[0, 0, 0]]})", "zero"},
      {R"({"b_Tail01_012": [[1, 0]]})", "[x, y, z]"},
      {R"({"nope": [[1, 0, 0]]})", "no joint named 'nope'"},
      {R"({"b_Hip_01": [[1, 0, 0]]})", "removed"},
  };
  int k = 0;
  for (const auto& [text, expect] : cases) {
    const fs::path p = write(dir / ("pins" + std::to_string(k++) + ".json"), text);
    auto r = chimera_run({"fabricate", fox.string(), "--out", (dir / "out").string(), "--clip", "Survey",
                          "--height-mm", "160", "--pins", p.string()});
    EXPECT_EQ(r.exit_code, 2) << text << ": " << r.err;
    EXPECT_NE(r.err.find(expect), std::string::npos) << text << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  auto missing = chimera_run({"fabricate", fox.string(), "--out", (dir / "out").string(), "--pins", (dir / "none.json").string()});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_FALSE(fs::exists(dir / "out"));
}
