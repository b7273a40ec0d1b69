// SPDX-License-Identifier: GPL-3.0-or-later
#include "ingest_job.hpp"

#include <cctype>
#include <map>

#include "../ingest_record.hpp"
#include "../trace_sink.hpp"
#include "chimera/core/hash.hpp"
#include "chimera/ingest/ingest_character.hpp"
#include "chimera/workflow/carried_clips_check.hpp"
#include "chimera/io/load.hpp"
#include "chimera/repo/repository.hpp"

namespace chimera::studio {

namespace fs = std::filesystem;
using nlohmann::json;

const std::set<std::string> kUploadFormats = {"glb", "gltf", "iqm", "off", "obj", "fbx", "dae", "ply", "stl", "x"};

namespace {

// Rough share of an ingest's time spent before each step starts (measured on the bundled
// characters: the rig and weights steps dominate unrigged inputs).
double ingest_fraction(const std::string& step) {
  static const std::map<std::string, double> at = {{"load", 0.02},    {"watertight", 0.05}, {"label", 0.2},
                                                   {"rig", 0.2},      {"frame", 0.3},       {"weights", 0.45},
                                                   {"segment", 0.7},  {"symmetry", 0.85},   {"check", 0.92},
                                                   {"store", 0.97}};
  auto it = at.find(step);
  return it == at.end() ? 0.0 : it->second;
}

}  // namespace

std::string sanitize_filename(const std::string& given) {
  std::string s = given.substr(given.find_last_of("/\\") == std::string::npos ? 0 : given.find_last_of("/\\") + 1);
  for (char& c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) c = '_';
  while (!s.empty() && s.front() == '.') s.erase(0, 1);
  if (s.size() > 100) s = s.substr(s.size() - 100);
  return s;
}

Result<std::optional<CharacterClass>> class_param(const std::string& s) {
  if (s.empty() || s == "auto") return std::optional<CharacterClass>{};
  auto c = parse_character_class(s);
  if (!c || *c == CharacterClass::Unknown)
    return bad_input("", "unknown character class '" + s + "' (use auto, humanoid, quadruped or bird)");
  return std::optional<CharacterClass>{*c};
}

std::optional<Error> over_triangle_cap(const RiggedModel& m, long max_triangles, const std::string& filename) {
  if (max_triangles <= 0 || m.mesh.num_faces() <= max_triangles) return std::nullopt;
  // The words of `chimera ingest` (app/ingest.cpp), with the flag of `chimera serve`.
  return bad_input(filename, std::to_string(m.mesh.num_faces()) + " triangles exceed the ingest limit of " +
                                 std::to_string(max_triangles) + " (serve --max-triangles; 0 lifts it)");
}

Result<json> ingest_upload(const JobContext& ctx, const fs::path& file, const std::string& filename,
                           const std::string& name, std::optional<CharacterClass> cls, long max_triangles,
                           std::mutex& repo_mu, repo::Repository& repository) {
  ctx.progress(ingest_fraction("load"), "load");
  auto hash = sha256_files(io::input_files(file));
  if (!hash) return hash.error();
  auto model = io::load_model(file);
  if (!model) return bad_input(filename, model.error().message);
  if (auto over = over_triangle_cap(*model, max_triangles, filename)) return *over;
  const std::string base = name.empty() ? app::entry_name_from(filename) : name;
  model->meta.name = base;
  model->meta.source_file = filename;
  IngestOptions opts;
  opts.character_class = cls;
  opts.geometry_frame.trace = app::stderr_trace_if("CHIMERA_FRAME_DEBUG");
  opts.progress = [&](const std::string& step) {
    ctx.check_cancel();
    ctx.progress(ingest_fraction(step), step);
  };
  ctx.check_cancel();
  auto r = ingest_character(*model, opts);
  ctx.check_cancel();
  if (!r) {
    Error e = r.error();
    e.file = filename;  // the user's name for the file, not the upload directory's
    return e;
  }
  ctx.progress(ingest_fraction("store"), "store");
  std::lock_guard<std::mutex> lock(repo_mu);
  // A cancel (or the time limit) that came during the last step: nothing is added.
  ctx.check_cancel();
  // Checked again under the lock: two tabs may upload the same file at once.
  auto known = repository.find_by_source_hash(*hash);
  if (!known) return known.error();
  if (*known) return json{{"status", "unchanged"}, {"name", (*known)->name}, {"file", filename}};
  std::string final_name = base;
  for (int k = 2;; ++k) {
    auto taken = repository.find(final_name);
    if (!taken) return taken.error();
    if (!*taken) break;
    if (!name.empty()) return bad_input(filename, "entry name '" + name + "' is taken");
    final_name = base.substr(0, 60) + "-" + std::to_string(k);
  }
  r->model.meta.name = final_name;
  r->model.meta.entry = app::provenance(final_name, *hash, *r);  // so that `repo reindex` can rebuild the row
  if (Status s = repository.add(r->model, app::make_record(final_name, filename, *hash, *r)); !s) return s.error();
  const RiggedModel& m = r->model;
  json out{{"status", "added"},
              {"name", final_name},
              {"file", filename},
              {"class", to_string(m.meta.character_class)},
              {"vertices", m.mesh.num_vertices()},
              {"triangles", m.mesh.num_faces()},
              {"joints", m.skeleton.size()},
              {"parts", m.meta.parts.size()},
              {"report", r->report.to_json()}};
  const CarriedClipsCheck clips = check_carried_clips(*model, m);
  if (!clips.clips.empty()) out["surface_check"] = clips.to_json();
  return out;
}

}  // namespace chimera::studio
