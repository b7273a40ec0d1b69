// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The index record of a repository entry, computed from the entry's model and the provenance it
// carries (Metadata::entry): what `chimera ingest` adds and what `chimera repo reindex` rebuilds
// from the files, so both give the same rows.
#include "chimera/core/model.hpp"
#include "chimera/repo/repository.hpp"

namespace chimera::repo {

// Counts, class, source file, parts (joint chains by name, loop sizes, area and closed volume) and
// symmetry come from the model; name, source hash and timings from the provenance.
EntryRecord entry_record(const RiggedModel& m, const EntryProvenance& p);

}  // namespace chimera::repo
