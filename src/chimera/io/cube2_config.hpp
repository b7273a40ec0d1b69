// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Cube 2 (Sauerbraten) model configuration files: the .cfg files beside an IQM model that name its
// textures (iqmskin MESH FILE) and its animation-only IQM files (iqmanim NAME FILE), and the
// files they name, found beside the model.
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "chimera/core/model.hpp"

namespace chimera::io {

struct CubeConfig {
  std::map<std::string, std::string> skins;  // mesh name -> diffuse texture file (prefixes stripped)
  std::vector<std::string> anim_files;       // in order of first mention
};

// Splits a .cfg line into words: "quoted strings" are one word, // starts a comment.
std::vector<std::string> cfg_words(const std::string& line);
// "<compress:2><dds>skin.jpg" -> "skin.jpg": Cube 2 texture-loading flags precede the file name.
std::string strip_texture_flags(std::string s);
// Every .cfg file in the folder, in name order. A commented-out iqmanim line still names a clip
// (authors disable an animation so while its file ships beside the model).
CubeConfig read_cube_configs(const std::filesystem::path& folder);
// A file named in a .cfg: relative to the model's folder, or (Cube 2 paths such as
// "packages/models/x/y.jpg") just its file name in that folder. Empty when absent.
std::filesystem::path resolve_beside(const std::filesystem::path& folder, const std::string& name);
// The image file as-is when it is a PNG or JPEG (the two glTF allows); nullopt otherwise.
std::optional<Image> read_image(const std::filesystem::path& p);

}  // namespace chimera::io
