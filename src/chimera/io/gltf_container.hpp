// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The glTF reader's first step: the file's bytes checked before tinygltf sees them, for clear
// messages (and because tinygltf 2.7 reads past the end of a GLB whose BIN chunk header claims
// more than the file holds), then parsed by tinygltf. Errors are thrown as InputError (one line),
// converted to a Result by read_gltf.
#include <filesystem>
#include <string>
#include <vector>

#include "chimera/io/gltf_extras.hpp"

namespace chimera::io {

// A GLB container's header and chunks checked against its size; returns the JSON chunk.
std::string check_glb_container(const std::vector<std::uint8_t>& bytes);
// Missing external files and unsupported compression get their own message before tinygltf
// reports them in its own words. base_dir: where relative URIs point.
void precheck_json(const std::string& text, const std::filesystem::path& base_dir);
// The checks above, then tinygltf (images kept encoded). binary: a .glb.
tinygltf::Model load_with_tinygltf(const std::filesystem::path& path, const std::vector<std::uint8_t>& bytes, bool binary);

}  // namespace chimera::io
