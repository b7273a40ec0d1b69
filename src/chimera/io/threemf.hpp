// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// 3MF (3D Manufacturing Format) output: a zip package with one 3D model part in millimetres.
#include <filesystem>
#include <string>
#include <vector>

#include "chimera/core/mesh.hpp"
#include "chimera/core/status.hpp"

namespace chimera::io {

// Writes each mesh as its own <object> (named names[i]; "object N" when names is empty or the
// name is empty) with one <build> item each, coordinates taken as millimetres. Meshes are welded
// by exact position and degenerate triangles dropped, as 3MF requires. The file appears complete
// or not at all.
Status write_3mf_objects(const std::vector<Mesh>& meshes, const std::vector<std::string>& names,
                         const std::filesystem::path& path);

}  // namespace chimera::io
