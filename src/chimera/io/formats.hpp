// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The individual readers and writers behind load_model and save_model. Readers may return
// unwelded meshes; load_model welds and validates. Each reader rejects what it cannot read with an
// InputError-derived Error naming the problem.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "chimera/core/model.hpp"
#include "chimera/core/status.hpp"

namespace chimera::io {

Result<RiggedModel> read_gltf(const std::filesystem::path& path);
// Also reads the Cube 2 .cfg beside a base model (iqmanim lines) when sibling_animations is set.
Result<RiggedModel> read_iqm(const std::filesystem::path& path, bool sibling_animations);
// Clips of an animation-only IQM file, mapped onto `skeleton` by joint name.
// The .cfg files beside an IQM model and the animation files they name that exist (sorted).
std::vector<std::filesystem::path> iqm_attached_files(const std::filesystem::path& path);
Result<std::vector<Clip>> read_iqm_clips(const std::filesystem::path& path, const Skeleton& skeleton);
Result<RiggedModel> read_off(const std::filesystem::path& path);
// A BVH file as a model with a skeleton, one clip and no mesh. What it accepted but the user should
// hear about (a `Frames:` count that disagrees with the frame lines) is appended to *warnings.
Result<RiggedModel> read_bvh(const std::filesystem::path& path, std::vector<std::string>* warnings = nullptr);
Result<RiggedModel> read_with_assimp(const std::filesystem::path& path);

// entry_record: also store Metadata::entry (a repository writing its own entry file); else it is left out.
Status write_glb(const RiggedModel& m, const std::filesystem::path& path, int max_influences, bool binary,
                 bool entry_record = false);
Status write_obj(const RiggedModel& m, const std::filesystem::path& path);
Status write_stl(const RiggedModel& m, const std::filesystem::path& path);
Status write_3mf(const RiggedModel& m, const std::filesystem::path& path);

}  // namespace chimera::io
