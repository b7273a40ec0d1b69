// SPDX-License-Identifier: GPL-3.0-or-later
// Temporary placeholder until the real iqm_off_bvh code lands; deleted by its owner.
#include "chimera/io/formats.hpp"

namespace chimera::io {

namespace {
Error pending(const std::filesystem::path& p, const char* what) {
  return internal_error(p.string(), std::string(what) + " is not available in this build");
}
}  // namespace

Result<RiggedModel> read_iqm(const std::filesystem::path& p, bool) { return pending(p, "IQM reading"); }
Result<std::vector<Clip>> read_iqm_clips(const std::filesystem::path& p, const Skeleton&) { return pending(p, "IQM reading"); }
Result<RiggedModel> read_off(const std::filesystem::path& p) { return pending(p, "OFF reading"); }
Result<RiggedModel> read_bvh(const std::filesystem::path& p) { return pending(p, "BVH reading"); }

}  // namespace chimera::io
