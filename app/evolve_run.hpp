// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// An evolve run directory (the one `chimera evolve` writes, and the studio's evolution view
// reads and extends): a new run from repository entries, a continued run with the user's
// selection, and the state and lineage read back. The CLI and the studio both call these, so a
// run made in the studio is a run `chimera evolve --continue` can extend and vice versa.
//   inputs/NAME.glb        the initial set, copied from the repository
//   gen_N/sID.glb, .png     the suggestions of generation N and their thumbnails
//   gen_N/gallery.html      thumbnails and a three.js view (three/ holds the copied modules)
//   lineage.json            every shape: id, generation, parents, tool, parts
//   state.json              what a continue needs (seed, count, ids, preferences, population)
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "chimera/core/model.hpp"
#include "chimera/core/status.hpp"

namespace chimera::repo {
struct EntryRecord;
}

namespace chimera::app {

// Lineage entry of every shape of a run.
struct EvolveRecord {
  int id = -1, generation = 0;
  std::vector<int> parents;
  std::string tool, detail, name, file;  // file relative to the run directory
  std::vector<std::string> parts;
  double preference = 0, fitness = 0, plausibility = 0;
};

struct EvolveGenStats {
  int generation = 0;
  double diversity = 0;
  int candidates = 0, failed = 0, implausible = 0, suggestions = 0;
  std::vector<int> selected_before;  // the selection given before this generation
};

struct EvolveRunState {
  unsigned long long seed = 1;
  int count = 12;
  int generation = 0;  // last generation written
  int next_id = 0;
  bool stopped = false;  // diversity fell below the threshold
  std::vector<EvolveRecord> records;
  std::vector<int> population;  // ids the next generation evolves from
  std::vector<EvolveGenStats> generations;
};

// What the caller sees of a running evolution, and how it stops one.
struct EvolveHooks {
  int threads = 2;
  // Tools finished (done of total) in generation `generation`, from the calling thread.
  std::function<void(int generation, int done, int total)> progress;
  // The generation's suggestions are chosen and their files are being written.
  std::function<void(int generation, size_t suggestions)> writing;
  // A generation is in place: its summary (the objects of `chimera evolve --json`'s "generations").
  std::function<void(const nlohmann::json& summary)> generation_done;
  // A problem that does not stop the run (three.js missing for the gallery).
  std::function<void(const std::string& message)> warning;
  // Polled between tool applications and between files (from any thread); once true, the run
  // stops with an error and leaves nothing behind: a new run's directory is never created, a
  // continued run keeps its previous state and generations.
  std::function<bool()> cancelled;
};

struct EvolveRunResult {
  std::filesystem::path dir;
  EvolveRunState state;
  nlohmann::json generations = nlohmann::json::array();  // one summary per generation of this call
  double merge_seconds = 0, render_seconds = 0, write_seconds = 0;
};

struct EvolveInput {
  std::string name;           // repository entry name
  std::filesystem::path glb;  // its file, copied into inputs/
  RiggedModel model;
};

// The entries `names` refer to ("CesiumMan", "cesium_man" and "cesium-man" are the same), in
// order; BadInput naming the entries there are when one is unknown or named twice.
Result<std::vector<std::string>> resolve_entry_names(const std::vector<repo::EntryRecord>& entries,
                                                     const std::vector<std::string>& names,
                                                     const std::string& repo_label);

// A new run in `out` (absent or an empty directory): built in a temporary sibling directory and
// renamed into place at the end.
Result<EvolveRunResult> evolve_new_run(std::vector<EvolveInput> inputs, const std::filesystem::path& out, int count,
                                       unsigned long long seed, int generations, const EvolveHooks& hooks);

// The run in `dir` as state.json describes it.
Result<EvolveRunState> read_evolve_state(const std::filesystem::path& dir);

// Empty when every id names a shape of the run, else why not.
std::string check_selection(const EvolveRunState& st, const std::vector<int>& ids);

// Extends the run in `dir` (whose state is `st`, from read_evolve_state) by `generations`, with
// the `selected` ids marked as the user's picks. Each generation is moved into place as it
// completes and the JSON files follow at the end, so an interrupted continue leaves the
// previous state (a stray gen_N is overwritten next time).
Result<EvolveRunResult> evolve_continue_run(const std::filesystem::path& dir, EvolveRunState st,
                                            const std::vector<int>& selected, int generations,
                                            const EvolveHooks& hooks);

// lineage.json's content: {shapes: [records], generations: [stats]}.
nlohmann::json evolve_lineage_json(const EvolveRunState& st);
nlohmann::json evolve_record_json(const EvolveRecord& r);

}  // namespace chimera::app
