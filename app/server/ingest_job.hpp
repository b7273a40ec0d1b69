// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The studio's uploads and their "ingest" jobs: the body of `chimera ingest` for one uploaded
// file (the same loader, triangle cap, ingest_character, index record and repository add), and
// the checks an upload gets before a job is queued. No cpp-httplib here.
#include <cstddef>
#include <filesystem>
#include <mutex>
#include <optional>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "chimera/core/model.hpp"
#include "chimera/core/status.hpp"
#include "jobs.hpp"

namespace chimera::repo {
class Repository;
}

namespace chimera::studio {

// Single-file formats an upload may have: a glTF with external buffers or an IQM with separate
// animation files would need several files, which one upload cannot carry.
extern const std::set<std::string> kUploadFormats;

// The last component of a client-given file name (browsers send a bare name, curl may send a
// path with either separator), made safe as a file name.
std::string sanitize_filename(const std::string& given);

// "auto" or empty: none; else humanoid, quadruped or bird.
Result<std::optional<CharacterClass>> class_param(const std::string& s);

// `chimera ingest --max-triangles`, for a loaded upload: the CLI's message when the model has more
// than max_triangles triangles (0: no limit), else nullopt.
std::optional<Error> over_triangle_cap(const RiggedModel& m, long max_triangles, const std::string& filename);

// One ingest job: the file of an upload (DIR/studio/uploads/job-TOKEN/FILE), the user's file name,
// the entry name asked for (empty: from the file name) and class. repo_mu guards repository.
Result<nlohmann::json> ingest_upload(const JobContext& ctx, const std::filesystem::path& file,
                                     const std::string& filename, const std::string& name,
                                     std::optional<CharacterClass> cls, long max_triangles, std::mutex& repo_mu,
                                     repo::Repository& repository);

}  // namespace chimera::studio
