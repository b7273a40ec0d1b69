// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Writing characters: glTF binary (rigged, animated) and static OBJ, STL, 3MF.
#include <filesystem>

#include "chimera/core/model.hpp"
#include "chimera/core/status.hpp"

namespace chimera::io {

enum class Units { Model, Millimetres };

struct SaveOptions {
  Units units = Units::Model;
  // With Millimetres: scale so the model's height (its +Y extent) is this many mm. 0 uses
  // metres_per_unit from the metadata instead.
  double height_mm = 0.0;
  int max_influences = 4;  // glTF JOINTS_0/WEIGHTS_0; more go into JOINTS_1/WEIGHTS_1 up to 8
  // glTF: store Metadata::entry, the record of a repository entry (repo::Repository::add sets it);
  // every other file leaves it out, so nothing made from an entry passes for one.
  bool entry_record = false;
};

// Picks the writer by extension: .glb, .gltf (embedded buffers), .obj, .stl (binary), .3mf.
// The file appears complete or not at all. Print formats (STL, 3MF) are written +Z up.
Status save_model(const RiggedModel& m, const std::filesystem::path& path, const SaveOptions& opts = {});

const char* supported_output_formats();

}  // namespace chimera::io
