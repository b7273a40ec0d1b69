// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Bundled characters ingested once per test binary (ingest labels their joints and parts), with
// the default IngestOptions like `chimera ingest`; the error instead when loading or ingest fails.
// Shared by the merge, animate and external-checker tests (header-only; needs CHIMERA_DATA_DIR).
#include <filesystem>
#include <map>
#include <string>

#include "chimera/ingest/ingest_character.hpp"
#include "chimera/io/load.hpp"

namespace chimera::test {

inline const Result<RiggedModel>& ingested(const std::string& relative) {
  static std::map<std::string, Result<RiggedModel>> cache;
  auto it = cache.find(relative);
  if (it != cache.end()) return it->second;
  auto loaded = io::load_model(std::filesystem::path(CHIMERA_DATA_DIR) / relative);
  Result<RiggedModel> r = loaded.ok() ? Result<RiggedModel>(Error{}) : Result<RiggedModel>(loaded.error());
  if (loaded.ok()) {
    auto in = ingest_character(*loaded);
    r = in.ok() ? Result<RiggedModel>(std::move(in->model)) : Result<RiggedModel>(in.error());
  }
  return cache.emplace(relative, std::move(r)).first->second;
}

}  // namespace chimera::test
