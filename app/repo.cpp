// SPDX-License-Identifier: GPL-3.0-or-later
// `chimera repo list|show NAME|remove NAME|verify --repo DIR`, `chimera repo init DIR [--adopt]`,
// `chimera repo reindex DIR`.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "chimera/core/file.hpp"
#include "chimera/repo/folder_state.hpp"
#include "chimera/repo/repository.hpp"
#include "cli.hpp"
#include "ingest_record.hpp"

namespace chimera::app {

namespace fs = std::filesystem;

namespace {

nlohmann::json record_json(const repo::EntryRecord& e) {
  nlohmann::json j = {{"name", e.name},
                      {"class", e.character_class},
                      {"source_file", e.source_file},
                      {"source_hash", e.source_hash},
                      {"glb_hash", e.glb_hash},
                      {"vertices", e.vertices},
                      {"triangles", e.triangles},
                      {"joints", e.joints},
                      {"clips", e.clips},
                      {"unit_scale", e.unit_scale},
                      {"ingest_seconds", e.ingest_seconds}};
  nlohmann::json parts = nlohmann::json::array();
  for (const auto& p : e.parts)
    parts.push_back({{"label", p.label},
                     {"joint_chain", p.joint_chain},
                     {"loop_sizes", p.loop_sizes},
                     {"area", p.area},
                     {"volume", p.volume}});
  j["parts"] = parts;
  if (e.symmetry)
    j["symmetry"] = {{"normal", {e.symmetry->normal.x(), e.symmetry->normal.y(), e.symmetry->normal.z()}},
                     {"offset", e.symmetry->offset},
                     {"error", e.symmetry->error}};
  else
    j["symmetry"] = nullptr;
  return j;
}

// A missing repository, a lost index and a corrupt one are bad input, named with their fix.
Result<repo::Repository> open_existing(const std::string& dir) { return repo::Repository::open(dir, false); }

// Model files `init --adopt` ingests (the formats load_model reads that carry a surface).
bool adoptable_model(const fs::path& p) {
  static const char* kExt[] = {"glb", "gltf", "iqm", "off", "fbx", "dae", "x", "obj", "ply", "stl"};
  const std::string e = lower_extension(p);
  for (const char* k : kExt)
    if (e == k) return true;
  return false;
}

// The first of NAME, NAME-2, NAME-3... that is neither an entry nor a file in the folder nor taken.
std::string free_entry_name(const repo::Repository& r, const std::string& base, std::vector<std::string>& taken) {
  for (int k = 1;; ++k) {
    const std::string n = k == 1 ? base : base.substr(0, 60) + "-" + std::to_string(k);
    std::error_code ec;
    auto e = r.find(n);
    if (!e) return n;  // the index cannot be read: the add that follows reports it
    if (!*e && !fs::exists(r.glb_path(n), ec) && std::find(taken.begin(), taken.end(), n) == taken.end()) {
      taken.push_back(n);
      return n;
    }
  }
}

int run_init(const RepoArgs& a) {
  auto r = repo::Repository::init(a.repo, a.adopt);
  if (!r) return report(r.error());
  nlohmann::json indexed = nlohmann::json::array(), ingested = nlohmann::json::array();
  size_t adopted = 0;
  if (a.adopt) {
    std::vector<fs::path> files;
    std::error_code ec;
    for (fs::directory_iterator it(a.repo, ec), end; !ec && it != end; it.increment(ec))
      if (it->is_regular_file(ec)) files.push_back(it->path());
    std::sort(files.begin(), files.end());
    IngestArgs ia;
    ia.repo = a.repo;
    ia.json = a.json;
    std::vector<std::string> taken;
    for (const fs::path& f : files) {
      if (repo::is_entry_file(f)) {
        auto e = r->find(f.stem().string());
        if (e && *e) continue;  // indexed already
        if (Status s = r->index_entry_file(f.filename().string()); !s) return report(s.error());
        indexed.push_back(f.stem().string());
        if (!a.json) std::printf("%s: indexed as entry %s\n", f.string().c_str(), f.stem().string().c_str());
      } else if (adoptable_model(f)) {
        ia.files.push_back(f.string());
        ia.names.push_back(free_entry_name(*r, entry_name_from(f), taken));
      }
    }
    adopted = ia.files.size();
    if (!ia.files.empty()) {
      nlohmann::json results;
      ia.collect = a.json ? &results : nullptr;
      if (int rc = run_ingest(ia); rc != kExitOk) return rc;
      if (a.json) ingested = results;
    }
  }
  if (a.json)
    std::cout << nlohmann::json({{"repo", a.repo}, {"indexed", indexed}, {"ingested", ingested}}).dump(2) << "\n";
  else
    std::printf("repository %s ready: %zu entry file(s) indexed, %zu other model file(s) ingested or found already in it (their files left as they are)\n",
                a.repo.c_str(), indexed.size(), adopted);
  return kExitOk;
}

int run_reindex(const RepoArgs& a) {
  auto rep = repo::Repository::reindex(a.repo);
  if (!rep) return report(rep.error());
  if (a.json) {
    nlohmann::json probs = nlohmann::json::array();
    for (const auto& p : rep->problems) probs.push_back({{"name", p.name}, {"problem", p.problem}});
    std::cout << nlohmann::json({{"indexed", rep->indexed},
                                 {"skipped", rep->skipped},
                                 {"problems", probs},
                                 {"moved_aside", rep->moved_aside.empty() ? nlohmann::json(nullptr)
                                                                          : nlohmann::json(rep->moved_aside)}})
                     .dump(2)
              << "\n";
  } else {
    if (!rep->moved_aside.empty()) std::printf("the corrupt index was moved to %s\n", rep->moved_aside.c_str());
    for (const auto& s : rep->skipped) std::printf("%s: not an entry file, left alone\n", s.c_str());
    for (const auto& p : rep->problems) std::printf("%s: %s\n", p.name.c_str(), p.problem.c_str());
    std::printf("%zu entries indexed in %s\n", rep->indexed.size(), a.repo.c_str());
  }
  if (!rep->problems.empty()) {
    std::fprintf(stderr, "chimera: error: %s: %zu entry file(s) could not be indexed\n", a.repo.c_str(),
                 rep->problems.size());
    return kExitBadInput;
  }
  return kExitOk;
}

}  // namespace

int run_repo(const RepoArgs& a) {
  if (a.command == "init") return run_init(a);
  if (a.command == "reindex") return run_reindex(a);
  auto r = open_existing(a.repo);
  if (!r) return report(r.error());
  repo::Repository& repository = *r;

  if (a.command == "list") {
    auto entries = repository.list();
    if (!entries) return report(entries.error());
    if (a.json) {
      nlohmann::json j = nlohmann::json::array();
      for (const auto& e : *entries) j.push_back(record_json(e));
      std::cout << j.dump(2) << "\n";
      return kExitOk;
    }
    std::printf("%-20s %-10s %8s %8s %6s %5s %6s  %s\n", "name", "class", "vertices", "tris", "joints", "clips", "parts",
                "source");
    for (const auto& e : *entries)
      std::printf("%-20s %-10s %8d %8d %6d %5d %6zu  %s\n", e.name.c_str(), e.character_class.c_str(), e.vertices,
                  e.triangles, e.joints, e.clips, e.parts.size(), e.source_file.c_str());
    std::printf("%zu entries in %s\n", entries->size(), a.repo.c_str());
    return kExitOk;
  }

  if (a.command == "show") {
    auto e = repository.find(a.name);
    if (!e) return report(e.error());
    if (!*e) return report(Error{ErrorKind::BadInput, a.repo, "no entry named '" + a.name + "'"});
    auto model = repository.load(a.name);
    if (!model) return report(model.error());
    nlohmann::json j = record_json(**e);
    nlohmann::json joints = nlohmann::json::array();
    for (const auto& jt : model->skeleton.joints)
      joints.push_back({{"name", jt.name},
                        {"label", jt.label},
                        {"parent", jt.parent >= 0 ? nlohmann::json(model->skeleton.joints[jt.parent].name)
                                                  : nlohmann::json(nullptr)}});
    j["joint_list"] = joints;
    nlohmann::json clips = nlohmann::json::array();
    for (const auto& c : model->clips) clips.push_back({{"name", c.name}, {"duration", c.duration()}});
    j["clip_list"] = clips;
    j["glb"] = repository.glb_path(a.name).string();
    j["report"] = nlohmann::json::parse((*e)->report_json, nullptr, false);
    j["timings"] = nlohmann::json::parse((*e)->timings_json, nullptr, false);
    if (a.json) {
      std::cout << j.dump(2) << "\n";
      return kExitOk;
    }
    const auto& rec = **e;
    std::printf("%s (%s) from %s\n", rec.name.c_str(), rec.character_class.c_str(), rec.source_file.c_str());
    std::printf("  %d vertices, %d triangles, %d joints, %d clips, ingested in %.2f s\n", rec.vertices, rec.triangles,
                rec.joints, rec.clips, rec.ingest_seconds);
    if (rec.symmetry)
      std::printf("  symmetry plane: normal (%.3f %.3f %.3f), offset %.4g, error %.4g\n", rec.symmetry->normal.x(),
                  rec.symmetry->normal.y(), rec.symmetry->normal.z(), rec.symmetry->offset, rec.symmetry->error);
    std::printf("  parts:\n");
    for (const auto& p : rec.parts) {
      std::printf("    %-12s loops", p.label.c_str());
      for (int n : p.loop_sizes) std::printf(" %d", n);
      std::printf(", area %.4g, volume %.4g, joints %zu\n", p.area, p.volume, p.joint_chain.size());
    }
    std::printf("  joints:\n");
    for (const auto& jt : model->skeleton.joints)
      std::printf("    %-28s %s\n", jt.name.c_str(), jt.label.c_str());
    return kExitOk;
  }

  if (a.command == "remove") {
    auto e = repository.find(a.name);
    if (!e) return report(e.error());
    if (!*e) return report(Error{ErrorKind::BadInput, a.repo, "no entry named '" + a.name + "'"});
    if (Status s = repository.remove(a.name); !s) return report(s.error());
    if (a.json) std::cout << nlohmann::json({{"removed", a.name}}).dump(2) << "\n";
    else std::printf("removed %s\n", a.name.c_str());
    return kExitOk;
  }

  // verify
  auto v = repository.verify();
  if (!v) return report(v.error());
  if (a.json) {
    nlohmann::json probs = nlohmann::json::array();
    for (const auto& p : v->problems) probs.push_back({{"name", p.name}, {"problem", p.problem}});
    std::cout << nlohmann::json({{"entries", v->entries}, {"ok", v->ok()}, {"problems", probs}}).dump(2) << "\n";
  } else {
    for (const auto& p : v->problems) std::printf("%s: %s\n", p.name.c_str(), p.problem.c_str());
    std::printf("%d entries, %zu problems\n", v->entries, v->problems.size());
  }
  if (!v->ok()) {
    std::fprintf(stderr, "chimera: error: %s: repository has %zu problem(s)\n", a.repo.c_str(), v->problems.size());
    return kExitBadInput;
  }
  return kExitOk;
}

}  // namespace chimera::app
