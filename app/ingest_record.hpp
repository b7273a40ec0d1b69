// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// What `chimera ingest` stores for one character, shared with the studio's upload job so that
// both write the same index rows.
#include <filesystem>
#include <string>

#include "chimera/ingest/ingest_character.hpp"
#include "chimera/repo/repository.hpp"

namespace chimera::app {

// A file stem that Repository::valid_name accepts: other characters become '_'.
std::string entry_name_from(const std::filesystem::path& file);

// The provenance Repository::add stores in the entry's glb (so `repo reindex` can rebuild the row).
EntryProvenance provenance(const std::string& name, const std::string& hash, const IngestResult& r);

repo::EntryRecord make_record(const std::string& name, const std::string& source, const std::string& hash,
                              const IngestResult& r);

}  // namespace chimera::app
