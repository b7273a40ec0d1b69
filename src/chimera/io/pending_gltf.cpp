// SPDX-License-Identifier: GPL-3.0-or-later
// Temporary placeholder until the real gltf code lands; deleted by its owner.
#include "chimera/io/formats.hpp"

namespace chimera::io {

namespace {
Error pending(const std::filesystem::path& p, const char* what) {
  return internal_error(p.string(), std::string(what) + " is not available in this build");
}
}  // namespace

Result<RiggedModel> read_gltf(const std::filesystem::path& p) { return pending(p, "glTF reading"); }
Status write_glb(const RiggedModel&, const std::filesystem::path& p, int, bool) { return pending(p, "glTF writing"); }

}  // namespace chimera::io
