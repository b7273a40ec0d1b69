// SPDX-License-Identifier: GPL-3.0-or-later
// `chimera ingest FILE... --repo DIR`: load, ingest_character, and add to the repository.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <nlohmann/json.hpp>

#include "chimera/core/hash.hpp"
#include "chimera/core/geometry.hpp"
#include "chimera/ingest/ingest_character.hpp"
#include "chimera/workflow/carried_clips_check.hpp"
#include "chimera/io/load.hpp"
#include "chimera/repo/entry_record.hpp"
#include "chimera/repo/folder_state.hpp"
#include "chimera/repo/repository.hpp"
#include "cli.hpp"
#include "ingest_record.hpp"
#include "trace_sink.hpp"

namespace chimera::app {

namespace fs = std::filesystem;

std::string entry_name_from(const fs::path& file) {
  std::string s = file.stem().string();
  for (char& c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) c = '_';
  while (!s.empty() && s.front() == '.') s.erase(0, 1);
  if (s.size() > 64) s.resize(64);
  return s.empty() ? std::string("character") : s;
}

repo::EntryRecord make_record(const std::string& name, const std::string& source, const std::string& hash,
                              const IngestResult& r) {
  repo::EntryRecord rec = repo::entry_record(r.model, provenance(name, hash, r));
  rec.source_file = source;
  return rec;
}

EntryProvenance provenance(const std::string& name, const std::string& hash, const IngestResult& r) {
  return EntryProvenance{name, hash, r.report.total_seconds, r.report.timings_json().dump(), r.report.to_json().dump()};
}

int run_ingest(const IngestArgs& a) {
  if (!a.name.empty() && a.files.size() != 1)
    return report(Error{ErrorKind::BadInput, a.name, "--name needs exactly one input file"});
  if (!a.name.empty() && !repo::Repository::valid_name(a.name))
    return report(Error{ErrorKind::BadInput, a.name, "invalid entry name (use letters, digits, '_', '-', '.'; at most 64)"});
  IngestOptions opts;
  opts.geometry_frame.trace = stderr_trace_if("CHIMERA_FRAME_DEBUG");
  if (a.character_class != "auto") {
    auto c = parse_character_class(a.character_class);
    if (!c || *c == CharacterClass::Unknown)
      return report(Error{ErrorKind::BadInput, a.character_class,
                          "unknown character class (use auto, humanoid, quadruped or bird)"});
    opts.character_class = c;
  }
  opts.reskin = a.reskin;
  const bool tty = isatty(fileno(stderr)) && !a.quiet;
  // Refused before any work: a folder of somebody's files is not a repository to fill.
  if (std::string why = repo::folder_refusal(a.repo, repo::inspect_folder(a.repo), true); !why.empty())
    return report(Error{ErrorKind::BadInput, a.repo, why});

  // The repository is created only when the first entry is added, so a failed first ingest
  // leaves no trace.
  std::optional<repo::Repository> repository;
  auto open_repository = [&](bool create) -> Status {
    if (repository) return {};
    std::error_code ec;
    if (!create && !fs::exists(fs::path(a.repo) / "index.sqlite", ec)) return {};
    auto r = repo::Repository::open(a.repo, create);
    if (!r) return r.error();
    repository.emplace(std::move(*r));
    return {};
  };
  if (Status s = open_repository(false); !s) return report(s.error());

  nlohmann::json results = nlohmann::json::array();
  int index = 0;
  for (const std::string& file : a.files) {
    ++index;
    io::LoadOptions lo;
    for (const auto& f : a.anims) lo.extra_clips.emplace_back(f);
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) return report(Error{ErrorKind::BadInput, file, "no such file"});
    auto hash = sha256_files(io::input_files(file, lo));
    if (!hash) return report(hash.error());
    Result<std::optional<repo::EntryRecord>> known = std::optional<repo::EntryRecord>{};
    if (repository) known = repository->find_by_source_hash(*hash);
    if (!known) return report(known.error());
    if (*known) {
      if (!a.json) std::printf("%s: already ingested as %s (same source hash), nothing to do\n", file.c_str(), (*known)->name.c_str());
      results.push_back({{"file", file}, {"name", (*known)->name}, {"status", "unchanged"}});
      continue;
    }
    const std::string name = !a.names.empty() ? a.names[index - 1] : a.name.empty() ? entry_name_from(file) : a.name;
    auto model = io::load_model(file, lo);
    if (!model) return report(model.error());
    if (a.max_triangles > 0 && model->mesh.num_faces() > a.max_triangles)
      return report(Error{ErrorKind::BadInput, file,
                          std::to_string(model->mesh.num_faces()) + " triangles exceed the ingest limit of " +
                              std::to_string(a.max_triangles) + " (--max-triangles; 0 lifts it)"});
    model->meta.name = name;
    // A glb written by chimera carries the source_file of its own origin; errors and the index
    // name the file the user gave.
    model->meta.source_file = file;
    if (tty)
      opts.progress = [&](const std::string& step) {
        std::fprintf(stderr, "\r[%d/%zu] %s: %-12s", index, a.files.size(), name.c_str(), step.c_str());
        std::fflush(stderr);
      };
    auto r = ingest_character(*model, opts);
    if (tty) std::fprintf(stderr, "\r\033[K");
    if (!r) return report(r.error());
    if (Status s = open_repository(true); !s) return report(s.error());
    r->model.meta.entry = provenance(name, *hash, *r);
    if (Status s = repository->add(r->model, make_record(name, file, *hash, *r)); !s) return report(s.error());

    const IngestReport& rep = r->report;
    const RiggedModel& m = r->model;
    nlohmann::json j = {{"file", file},
                        {"name", name},
                        {"status", "added"},
                        {"class", to_string(m.meta.character_class)},
                        {"vertices", m.mesh.num_vertices()},
                        {"triangles", m.mesh.num_faces()},
                        {"joints", m.skeleton.size()},
                        {"parts", m.meta.parts.size()},
                        {"report", rep.to_json()}};
    const CarriedClipsCheck clips = check_carried_clips(*model, m);
    if (!clips.clips.empty()) j["surface_check"] = clips.to_json();
    results.push_back(j);
    if (a.json) continue;
    std::printf("%s -> %s (%s", file.c_str(), repository->glb_path(name).c_str(), to_string(m.meta.character_class));
    if (rep.class_source == "guessed") std::printf(", guessed: %s", rep.class_reason.c_str());
    std::printf(")\n");
    std::printf("  watertight: %s\n", rep.watertight.summary().c_str());
    std::printf("  frame: %s, scale %.6g\n", rep.frame.method.c_str(), rep.frame.scale);
    if (rep.autorigged) {
      std::printf("  rig: %s template embedded, %d of %d joints inside", to_string(m.meta.character_class),
                  rep.joints_inside, m.skeleton.size());
      if (!rep.dropped_joints.empty()) std::printf(", dropped %zu optional joints", rep.dropped_joints.size());
      std::printf("; weights by bone heat\n");
    } else {
      std::printf("  rig: kept the artist's %d joints (%d inside)%s; labels by %s\n", m.skeleton.size(), rep.joints_inside,
                  rep.reskinned ? ", weights recomputed by bone heat" : "", rep.labels.method.c_str());
    }
    std::printf("  parts:");
    for (const Part& p : m.meta.parts) std::printf(" %s", p.label.c_str());
    std::printf("\n  symmetry: normal (%.3f %.3f %.3f), error %.3g of the diagonal\n", rep.symmetry.plane.normal.x(),
                rep.symmetry.plane.normal.y(), rep.symmetry.plane.normal.z(), rep.symmetry.relative_error);
    if (!clips.clips.empty())
      std::printf("  clips: %zu carried, largest stretch %.1fx (%s), as loaded %.1fx; %d over the %.0fx limit (as loaded %d)\n",
                  clips.clips.size(), clips.max_stretch(), clips.worst().c_str(),
                  clips.max_stretch_as_loaded(), clips.over_limit(), clips.limit, clips.over_limit_as_loaded());
    std::printf("  %d vertices, %d triangles, %.2f s\n", m.mesh.num_vertices(), m.mesh.num_faces(), rep.total_seconds);
  }
  if (a.collect) *a.collect = results;
  else if (a.json) std::cout << results.dump(2) << "\n";
  return kExitOk;
}

}  // namespace chimera::app
