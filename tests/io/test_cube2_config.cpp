// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <fstream>

#include "chimera/io/cube2_config.hpp"

using namespace chimera::io;
namespace fs = std::filesystem;

TEST(Cube2Config, WordsQuotesCommentsAndTextureFlags) {
  EXPECT_EQ(cfg_words("iqmskin body \"<compress:2>skin one.jpg\" // the body"),
            (std::vector<std::string>{"iqmskin", "body", "<compress:2>skin one.jpg"}));
  EXPECT_EQ(cfg_words("   // only a comment"), std::vector<std::string>{});
  EXPECT_EQ(strip_texture_flags("<compress:2><dds>skin.jpg"), "skin.jpg");
  EXPECT_EQ(strip_texture_flags("plain.png"), "plain.png");
}

TEST(Cube2Config, SkinsAndAnimationsFromEveryCfgBesideTheModel) {
  const fs::path dir = fs::temp_directory_path() / ("chimera_cube2_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  fs::create_directories(dir / "sub");
  std::ofstream(dir / "a.cfg") << "iqmskin body <dds>packages/models/x/skin.jpg\niqmanim run run.iqm\n"
                                  "// iqmanim punch punch.iqm\niqmskin body other.jpg\n";
  std::ofstream(dir / "b.cfg") << "iqmanim run run.iqm\niqmanim idle \"idle.iqm\"\n";
  std::ofstream(dir / "skin.jpg") << "x";
  const CubeConfig c = read_cube_configs(dir);
  ASSERT_EQ(c.skins.size(), 1u);
  EXPECT_EQ(c.skins.at("body"), "packages/models/x/skin.jpg");  // the first mention wins
  // In file-name order, first mention only; the commented-out line still names its clip.
  EXPECT_EQ(c.anim_files, (std::vector<std::string>{"run.iqm", "punch.iqm", "idle.iqm"}));
  // A Cube 2 package path resolves to the file of that name beside the model.
  EXPECT_EQ(resolve_beside(dir, c.skins.at("body")), dir / "skin.jpg");
  EXPECT_TRUE(resolve_beside(dir, "missing.jpg").empty());
  // Not a PNG or JPEG: no image.
  EXPECT_FALSE(read_image(dir / "skin.jpg").has_value());
  fs::remove_all(dir);
}
