// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Reading characters from files: one entry point that picks the reader by content and extension.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "chimera/core/model.hpp"
#include "chimera/core/status.hpp"

namespace chimera::io {

struct LoadOptions {
  // Clip files to attach (IQM animation files, BVH, glTF with the same joint names).
  std::vector<std::filesystem::path> extra_clips;
  // IQM: attach the animation-only files that the model's .cfg files list beside it.
  bool sibling_animations = true;
  // Larger files are refused before reading: the readers hold the whole file and build tables of
  // a few times its size, so this bounds their memory (1 GiB of OFF is ~25M triangles, far
  // beyond what the later stages handle; docs/HARDENING.md). 0: no limit.
  std::uintmax_t max_file_bytes = std::uintmax_t(1) << 30;
};

// Reads glTF (.glb/.gltf), IQM, OFF/COFF, BVH, and through assimp FBX, DAE, X, OBJ, PLY, STL.
// The result is welded (one vertex per surface point), validated, with normalized weights.
Result<RiggedModel> load_model(const std::filesystem::path& path, const LoadOptions& opts = {});

// A model and what its readers accepted but the user should hear about, one line each without the
// file name (a BVH whose `Frames:` count disagrees with its frame lines). The app prints them; the
// library does not.
struct LoadedModel {
  RiggedModel model;
  std::vector<std::string> warnings;
};
Result<LoadedModel> load_model_with_warnings(const std::filesystem::path& path, const LoadOptions& opts = {});

// Every file load_model(path, opts) reads: the model, the clip files, and for IQM the .cfg files
// beside it and the animations they name. Their hash identifies an input (repository dedup).
std::vector<std::filesystem::path> input_files(const std::filesystem::path& path, const LoadOptions& opts = {});

// Format names load_model accepts, for --help texts.
const char* supported_input_formats();

}  // namespace chimera::io
