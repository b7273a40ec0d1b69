// SPDX-License-Identifier: GPL-3.0-or-later
// Temporary placeholder until the real assimp_static code lands; deleted by its owner.
#include "chimera/io/formats.hpp"

namespace chimera::io {

namespace {
Error pending(const std::filesystem::path& p, const char* what) {
  return internal_error(p.string(), std::string(what) + " is not available in this build");
}
}  // namespace

Result<RiggedModel> read_with_assimp(const std::filesystem::path& p) { return pending(p, "assimp reading"); }
Status write_obj(const RiggedModel&, const std::filesystem::path& p) { return pending(p, "OBJ writing"); }
Status write_stl(const RiggedModel&, const std::filesystem::path& p) { return pending(p, "STL writing"); }
Status write_3mf(const RiggedModel&, const std::filesystem::path& p) { return pending(p, "3MF writing"); }

}  // namespace chimera::io
