// SPDX-License-Identifier: GPL-3.0-or-later
// Temporary: formats whose reader or writer is still being written. Each owner deletes its own
// function here when adding the real one; this file goes when it is empty.
#include "chimera/io/formats.hpp"

namespace chimera::io {

namespace {
Error pending(const std::filesystem::path& p, const char* what) {
  return internal_error(p.string(), std::string(what) + " is not available in this build");
}
}  // namespace

Result<RiggedModel> read_gltf(const std::filesystem::path& p) { return pending(p, "glTF reading"); }
Status write_glb(const RiggedModel&, const std::filesystem::path& p, int, bool) { return pending(p, "glTF writing"); }
Result<RiggedModel> read_iqm(const std::filesystem::path& p, bool) { return pending(p, "IQM reading"); }
Result<std::vector<Clip>> read_iqm_clips(const std::filesystem::path& p, const Skeleton&) { return pending(p, "IQM reading"); }
Result<RiggedModel> read_off(const std::filesystem::path& p) { return pending(p, "OFF reading"); }
Result<RiggedModel> read_bvh(const std::filesystem::path& p) { return pending(p, "BVH reading"); }
Result<RiggedModel> read_with_assimp(const std::filesystem::path& p) { return pending(p, "assimp reading"); }
Status write_obj(const RiggedModel&, const std::filesystem::path& p) { return pending(p, "OBJ writing"); }
Status write_stl(const RiggedModel&, const std::filesystem::path& p) { return pending(p, "STL writing"); }
Status write_3mf(const RiggedModel&, const std::filesystem::path& p) { return pending(p, "3MF writing"); }

}  // namespace chimera::io
