// SPDX-License-Identifier: GPL-3.0-or-later
// chimera evolve: set evolution over repository entries (paper section 6). The run directory and
// its generations are written by evolve_run.{hpp,cpp}, which the studio calls too; this file is
// the command: arguments, the repository, the terminal progress and the report.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "chimera/repo/repository.hpp"
#include "cli.hpp"
#include "evolve_run.hpp"

namespace chimera::app {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');) {
    item.erase(0, item.find_first_not_of(" \t"));
    item.erase(item.find_last_not_of(" \t") + 1);
    out.push_back(item);
  }
  return out;
}

// The terminal's progress line and the one line per generation.
EvolveHooks cli_hooks(const EvolveArgs& a) {
  EvolveHooks h;
  h.threads = a.threads;
  const bool tty = isatty(fileno(stderr)) && !a.json;
  if (tty) {
    h.progress = [](int gen, int done, int total) {
      std::fprintf(stderr, "\rgeneration %d: tool %d/%d   ", gen, done, total);
      std::fflush(stderr);
    };
    h.writing = [](int gen, size_t n) { std::fprintf(stderr, "\rgeneration %d: rendering %zu thumbnails   ", gen, n); };
  }
  h.generation_done = [tty, json_out = a.json](const json& g) {
    if (tty) std::fprintf(stderr, "\r\033[K");
    if (json_out) return;
    std::printf("generation %d: %zu suggestions (%d tried, %d failed, %d implausible), diversity %.4f%s, tools",
                g["generation"].get<int>(), g["suggestions"].get<size_t>(), g["candidates"].get<int>(),
                g["failed"].get<int>(), g["implausible"].get<int>(), g["diversity"].get<double>(),
                g["stopped"].get<bool>() ? " (below the threshold: stopping)" : "");
    for (const auto& [k, v] : g["tools"].items()) std::printf(" %s %d", k.c_str(), v.get<int>());
    std::printf("; %.2f s tools, %.2f s thumbnails\n", g["merge_seconds"].get<double>(),
                g["render_seconds"].get<double>());
  };
  h.warning = [](const std::string& m) { std::fprintf(stderr, "chimera: warning: %s\n", m.c_str()); };
  return h;
}

int print_summary(const EvolveArgs& a, const EvolveRunResult& r) {
  const EvolveRunState& st = r.state;
  const fs::path& run_dir = r.dir;
  if (a.json) {
    json j{{"out", run_dir.string()},
           {"generation", st.generation},
           {"next_id", st.next_id},
           {"stopped", st.stopped},
           {"generations", r.generations},
           {"seconds", {{"tools", r.merge_seconds}, {"thumbnails", r.render_seconds}, {"glb", r.write_seconds}}}};
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("wrote %s (generations up to %d; gallery %s/gen_%d/gallery.html, lineage %s/lineage.json)\n",
                run_dir.string().c_str(), st.generation, run_dir.string().c_str(), st.generation,
                run_dir.string().c_str());
  }
  return kExitOk;
}

int run_new(const EvolveArgs& a) {
  if (a.repo.empty()) return report(bad_input("", "--repo is required (or --continue DIR)"));
  if (a.out.empty()) return report(bad_input("", "--out is required"));
  const std::vector<std::string> names = split_list(a.from);
  if (a.from.empty() || names.empty()) return report(bad_input("", "--from needs at least one entry name"));
  for (const auto& n : names)
    if (n.empty()) return report(bad_input("", "--from has an empty name in '" + a.from + "'"));
  auto repository = repo::Repository::open(a.repo, false);
  if (!repository) return report(repository.error());
  auto entries = repository->list();
  if (!entries) return report(entries.error());
  const fs::path out = fs::absolute(a.out).lexically_normal();
  if (fs::exists(out) && !(fs::is_directory(out) && fs::is_empty(out)))
    return report(bad_input(out.string(), "already exists; use --continue to extend a run, or another --out"));
  auto resolved = resolve_entry_names(*entries, names, a.repo);
  if (!resolved) return report(resolved.error());
  std::vector<EvolveInput> inputs;
  for (const auto& name : *resolved) {
    auto m = repository->load(name);
    if (!m) return report(m.error());
    inputs.push_back({name, repository->glb_path(name), std::move(*m)});
  }
  auto r = evolve_new_run(std::move(inputs), out, a.count, a.seed, a.generations, cli_hooks(a));
  if (!r) return report(r.error());
  return print_summary(a, *r);
}

int run_continue(const EvolveArgs& a) {
  const fs::path dir = fs::absolute(a.continue_dir).lexically_normal();
  auto parsed = read_evolve_state(dir);
  if (!parsed) return report(parsed.error());
  std::vector<int> selected;
  if (!a.select.empty()) {
    for (const auto& item : split_list(a.select)) {
      int id = -1;
      try {
        size_t used = 0;
        id = std::stoi(item, &used);
        if (used != item.size()) id = -1;
      } catch (const std::exception&) {
        id = -1;
      }
      if (id < 0 || !check_selection(*parsed, {id}).empty())
        return report(bad_input(a.select, "bad --select index '" + item + "' (ids 0 to " +
                                              std::to_string(parsed->next_id - 1) + ", see lineage.json)"));
      selected.push_back(id);
    }
  }
  auto r = evolve_continue_run(dir, std::move(*parsed), selected, a.generations, cli_hooks(a));
  if (!r) return report(r.error());
  return print_summary(a, *r);
}

}  // namespace

int run_evolve(const EvolveArgs& a) {
  if (!a.continue_dir.empty()) return run_continue(a);
  return run_new(a);
}

}  // namespace chimera::app
