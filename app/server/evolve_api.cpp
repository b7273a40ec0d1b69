// SPDX-License-Identifier: GPL-3.0-or-later
// The studio's evolution API (evolve_api.hpp). The evolution itself is app/evolve_run.cpp, the
// code `chimera evolve` runs.
#include "evolve_api.hpp"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <random>

#include "../evolve_run.hpp"
#include "chimera/core/file.hpp"
#include "chimera/repo/repository.hpp"
#include "jobs.hpp"
#include "safe_path.hpp"

namespace chimera::studio {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace chimera::app;

namespace {

// K per generation: the paper's galleries show a dozen; more than four dozen would take minutes
// per click on a laptop and fill no screen.
constexpr int kMaxCount = 48;
constexpr int kMaxGenerations = 10;

using api::error;
using api::not_allowed;


double now_seconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// A run directory's copy in which every file is a hard link: a continue replaces gen_N and the
// JSON files by renames and never writes into an existing file, so the base stays as it was.
Status clone_run(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::create_directories(to, ec);
  if (ec) return internal_error(to.string(), "cannot create: " + ec.message());
  for (auto it = fs::recursive_directory_iterator(from, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    const fs::path rel = fs::relative(it->path(), from, ec);
    if (ec) break;
    const fs::path dst = to / rel;
    if (it->is_directory(ec)) {
      fs::create_directories(dst, ec);
    } else {
      fs::create_hard_link(it->path(), dst, ec);
      if (ec) {
        ec.clear();
        fs::copy_file(it->path(), dst, ec);
      }
    }
    if (ec) break;
  }
  if (ec) return internal_error(to.string(), "cannot clone the run: " + ec.message());
  return {};
}

// Integer ids from a JSON array; nullopt unless every element is a non-negative integer.
std::optional<std::vector<int>> id_list(const json& a) {
  if (!a.is_array()) return std::nullopt;
  std::vector<int> ids;
  for (const auto& v : a) {
    if (!v.is_number_integer() || v.get<long long>() < 0 || v.get<long long>() > 1'000'000) return std::nullopt;
    const int id = v.get<int>();
    if (std::find(ids.begin(), ids.end(), id) == ids.end()) ids.push_back(id);
  }
  return ids;
}

// Job progress: each generation has the same share, its tools 85% of it and its files the rest
// (measured on the bundled characters: thumbnails and glbs take about a sixth of a generation).
double fraction(int gen_index, int gens, double within) {
  return (gen_index + std::clamp(within, 0.0, 1.0)) / std::max(1, gens);
}

EvolveHooks job_hooks(const JobContext& ctx, int first_gen, int gens) {
  EvolveHooks h;
  h.threads = 2;
  h.cancelled = [&ctx] { return ctx.cancel_requested(); };
  h.progress = [&ctx, first_gen, gens](int gen, int done, int total) {
    ctx.progress(fraction(gen - first_gen, gens, 0.85 * done / std::max(1, total)),
                 "generation " + std::to_string(gen) + ": tools");
  };
  h.writing = [&ctx, first_gen, gens](int gen, size_t n) {
    ctx.progress(fraction(gen - first_gen, gens, 0.85),
                 "generation " + std::to_string(gen) + ": writing " + std::to_string(n) + " suggestions");
  };
  return h;
}

json job_result(const std::string& run, const EvolveRunResult& r) {
  return {{"run", run},
          {"generation", r.state.generation},
          {"stopped", r.state.stopped},
          {"generations", r.generations},
          {"seconds", {{"tools", r.merge_seconds}, {"thumbnails", r.render_seconds}, {"glb", r.write_seconds}}}};
}

std::string file_url(const std::string& run, int id, const char* ext) {
  return "/api/evolution/runs/" + run + "/" + std::to_string(id) + ext;
}

}  // namespace

EvolutionApi::EvolutionApi(fs::path studio_dir, JobManager& jobs, std::mutex& repo_mu, repo::Repository& repository)
    : dir_(std::move(studio_dir) / "evolution"), runs_(dir_ / "runs"), jobs_(jobs), repo_mu_(repo_mu),
      repository_(repository) {
  std::error_code ec;
  fs::create_directories(runs_, ec);
  // Runs being built when the server stopped: their jobs come back "interrupted" and nothing
  // will finish them. Finished runs have plain 16-hex names.
  std::vector<fs::path> stale;
  for (const auto& e : fs::directory_iterator(runs_, ec))
    if (!JobManager::valid_id(e.path().filename().string())) stale.push_back(e.path());
  for (const auto& p : stale) fs::remove_all(p, ec);
  // The run the view shows outlives its job's history (--keep-hours): it is the user's work.
  jobs_.keep_when([this](const std::string& rel) { return rel == "evolution/runs/" + current_run(); });
}

std::string EvolutionApi::current_run() {
  std::lock_guard<std::mutex> lock(mu_);
  std::ifstream in(dir_ / "current.json");
  if (!in) return "";
  const json j = json::parse(in, nullptr, false);
  if (!j.is_object() || !j.contains("run") || !j["run"].is_string()) return "";
  const std::string run = j["run"];
  std::error_code ec;
  if (!JobManager::valid_id(run) || !fs::is_regular_file(runs_ / run / "state.json", ec)) return "";
  return run;
}

void EvolutionApi::set_current(const std::string& run) {
  std::lock_guard<std::mutex> lock(mu_);
  (void)write_file_atomic(dir_ / "current.json", json{{"run", run}, {"updated", now_seconds()}}.dump() + "\n");
}

std::vector<int> EvolutionApi::selection_for(const std::string& run) {
  std::lock_guard<std::mutex> lock(mu_);
  std::ifstream in(dir_ / "selection.json");
  if (!in) return {};
  const json j = json::parse(in, nullptr, false);
  if (!j.is_object() || j.value("run", "") != run || !j.contains("selected")) return {};
  return id_list(j["selected"]).value_or(std::vector<int>{});
}

std::optional<ApiReply> EvolutionApi::handle(const std::string& m, const std::vector<std::string>& seg,
                                             const std::string& raw_target, const nlohmann::json& body) {
  const size_t n = seg.size();
  const bool get = m == "GET" || m == "HEAD";
  if (n == 2 && seg[1] == "evolve") {
    if (m != "POST") return not_allowed(m, "/api/evolve", "POST");
    return post_evolve(body);
  }
  if (n < 2 || seg[1] != "evolution") return std::nullopt;
  if (n == 2) {
    if (!get) return not_allowed(m, "/api/evolution", "GET");
    return get_evolution();
  }
  if (n == 3 && seg[2] == "selection") {
    if (get) {
      const std::string run = current_run();
      return ApiReply{200, {{"run", run.empty() ? json(nullptr) : json(run)}, {"selected", selection_for(run)}}, {}, {}};
    }
    if (m == "PUT" || m == "POST") return put_selection(body);
    return not_allowed(m, "/api/evolution/selection", "GET, PUT");
  }
  if (n == 5 && seg[2] == "runs") {
    if (!get) return not_allowed(m, "/api/evolution/runs/...", "GET");
    return get_file(seg[3], seg[4], raw_target);
  }
  return error(404, "no API endpoint /api/" + seg[1] + "/" + (n > 2 ? seg[2] : std::string()));
}

ApiReply EvolutionApi::post_evolve(const json& body) {
  if (!body.is_object()) return error(400, "the body must be a JSON object");
  json b = body;  // a copy: operator[] below may add the keys it looks up
  for (const auto& [k, v] : b.items())
    if (k != "from" && k != "select" && k != "run" && k != "count" && k != "generations" && k != "seed")
      return error(400, "unknown field \"" + k + "\" (from, select, run, count, generations, seed)");
  const bool from = b.contains("from"), select = b.contains("select");
  if (from == select)
    return error(400, "give \"from\": [entry names] for a new run, or \"select\": [ids] to continue the current one");
  int gens = 1;
  if (b.contains("generations")) {
    if (!b["generations"].is_number_integer()) return error(400, "\"generations\" must be an integer");
    if (b["generations"].get<long long>() < 1 || b["generations"].get<long long>() > kMaxGenerations)
      return error(400, "\"generations\" must be from 1 to " + std::to_string(kMaxGenerations));
    gens = b["generations"];
  }
  const std::string run = api::random_token();
  if (from) {
    if (b.contains("run")) return error(400, "\"run\" is for a continue (with \"select\")");
    const json& names = b["from"];
    if (!names.is_array() || names.empty()) return error(400, "\"from\" must be a non-empty array of entry names");
    std::vector<std::string> given;
    for (const auto& v : names) {
      if (!v.is_string()) return error(400, "\"from\" must hold entry names (strings)");
      given.push_back(v);
    }
    int count = 12;
    if (b.contains("count")) {
      if (!b["count"].is_number_integer()) return error(400, "\"count\" must be an integer");
      if (b["count"].get<long long>() < 1 || b["count"].get<long long>() > kMaxCount)
        return error(400, "\"count\" must be from 1 to " + std::to_string(kMaxCount));
      count = b["count"];
    }
    unsigned long long seed = 1;
    if (b.contains("seed")) {
      if (!b["seed"].is_number_unsigned()) return error(400, "\"seed\" must be a non-negative integer");
      seed = b["seed"];
    }
    std::vector<std::string> resolved;
    {
      std::lock_guard<std::mutex> lock(repo_mu_);
      auto entries = repository_.list();
      if (!entries) return error(500, entries.error().what());
      auto r = resolve_entry_names(*entries, given, "repository");
      if (!r) {
        const bool unknown = r.error().message.rfind("no entry", 0) == 0;
        return error(unknown ? 404 : 400, r.error().message);
      }
      resolved = *r;
    }
    const json params = {{"from", resolved}, {"count", count}, {"seed", seed}, {"generations", gens}, {"run", run}};
    const auto id = jobs_.submit("evolve", params, [this, resolved, count, seed, gens, run](const JobContext& ctx)
                                                              -> Result<json> {
      std::vector<EvolveInput> inputs;
      {
        std::lock_guard<std::mutex> lock(repo_mu_);
        for (const auto& name : resolved) {
          ctx.check_cancel();
          auto m = repository_.load(name);
          if (!m) return m.error();
          inputs.push_back({name, repository_.glb_path(name), std::move(*m)});
        }
      }
      ctx.progress(0.0, "generation 1: tools");
      auto r = evolve_new_run(std::move(inputs), runs_ / run, count, seed, gens, job_hooks(ctx, 1, gens));
      ctx.check_cancel();  // the run removed what it had written
      if (!r) return r.error();
      set_current(run);
      return job_result(run, *r);
    }, {}, [run](const std::string&) { return JobPaths{{}, {"evolution/runs/" + run}}; });
    if (!id) return error(429, api::kQueueFull);
    return {202, {{"job", *id}, {"url", "/api/jobs/" + *id}, {"run", run}}, {}, {}};
  }

  if (b.contains("count")) return error(400, "\"count\" is the run's (set when it started); leave it out with \"select\"");
  if (b.contains("seed")) return error(400, "\"seed\" is the run's (set when it started); leave it out with \"select\"");
  auto ids = id_list(b["select"]);
  if (!ids) return error(400, "\"select\" must be an array of shape ids (non-negative integers)");
  std::string base;
  if (b.contains("run")) {
    if (!b["run"].is_string() || !JobManager::valid_id(b["run"])) return error(400, "\"run\" must be a run id");
    base = b["run"];
  } else {
    base = current_run();
  }
  if (base.empty()) return error(409, "no evolution yet: start one with \"from\": [entry names]");
  auto st = read_evolve_state(runs_ / base);
  if (!st) return error(404, "no run '" + base + "'");
  if (std::string why = check_selection(*st, *ids); !why.empty()) return error(404, why);
  if (st->stopped && ids->empty())
    return error(400, "this run stopped (diversity below the threshold): select shapes to go on");
  const json params = {{"select", *ids}, {"base", base}, {"generations", gens}, {"run", run}};
  const std::vector<int> selected = *ids;
  const auto id = jobs_.submit("evolve", params, [this, base, selected, gens, run](const JobContext& ctx)
                                                            -> Result<json> {
    // The base is never written: the job evolves a clone and renames it into place when done.
    const fs::path work = runs_ / (".job-" + run), target = runs_ / run;
    auto drop = [&] {
      std::error_code ec;
      fs::remove_all(work, ec);
    };
    auto st = read_evolve_state(runs_ / base);
    if (!st) return st.error();
    if (Status s = clone_run(runs_ / base, work); !s) {
      drop();
      return s.error();
    }
    const int first = st->generation + 1;
    ctx.progress(0.0, "generation " + std::to_string(first) + ": tools");
    auto r = evolve_continue_run(work, std::move(*st), selected, gens, job_hooks(ctx, first, gens));
    if (!r || ctx.cancel_requested()) {
      drop();
      ctx.check_cancel();
      return r.error();
    }
    std::error_code ec;
    fs::rename(work, target, ec);
    if (ec) {
      drop();
      return internal_error(target.string(), "cannot move the run into place: " + ec.message());
    }
    set_current(run);
    return job_result(run, *r);
  }, {}, [run](const std::string&) {
    return JobPaths{{"evolution/runs/.job-" + run}, {"evolution/runs/" + run}};
  });
  if (!id) return error(429, api::kQueueFull);
  return {202, {{"job", *id}, {"url", "/api/jobs/" + *id}, {"run", run}, {"base", base}}, {}, {}};
}

ApiReply EvolutionApi::get_evolution() {
  const std::string run = current_run();
  json out = {{"run", nullptr},     {"generation", 0},          {"count", 0},
              {"stopped", false},   {"generations", json::array()}, {"suggestions", json::array()},
              {"shapes", json::array()}, {"selected", json::array()}};
  if (run.empty()) return {200, out, {}, {}};
  auto st = read_evolve_state(runs_ / run);
  if (!st) return error(500, st.error().what());
  out["run"] = run;
  out["generation"] = st->generation;
  out["count"] = st->count;
  out["seed"] = st->seed;
  out["stopped"] = st->stopped;
  out["selected"] = selection_for(run);
  const json lineage = evolve_lineage_json(*st);
  out["generations"] = lineage["generations"];
  for (const EvolveRecord& r : st->records) {
    json s = evolve_record_json(r);
    s.erase("file");
    s["glb"] = file_url(run, r.id, ".glb");
    if (r.generation > 0) s["png"] = file_url(run, r.id, ".png");
    if (r.generation == st->generation && r.generation > 0) out["suggestions"].push_back(s);
    out["shapes"].push_back(std::move(s));
  }
  return {200, out, {}, {}};
}

ApiReply EvolutionApi::put_selection(const json& body) {
  json b = body;  // a copy: operator[] below may add the keys it looks up
  if (!b.is_object() || !b.contains("selected")) return error(400, "selection needs \"selected\": an array of shape ids");
  auto ids = id_list(b["selected"]);
  if (!ids) return error(400, "\"selected\" must be an array of shape ids (non-negative integers)");
  const std::string run = current_run();
  if (run.empty()) return error(409, "no evolution yet: nothing to select");
  if (b.contains("run") && b["run"] != run)
    return error(409, "the run has changed (another tab evolved it): reload the view");
  auto st = read_evolve_state(runs_ / run);
  if (!st) return error(500, st.error().what());
  if (std::string why = check_selection(*st, *ids); !why.empty()) return error(404, why);
  const json j = {{"run", run}, {"selected", *ids}, {"updated", now_seconds()}};
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (Status s = write_file_atomic(dir_ / "selection.json", j.dump() + "\n"); !s) return error(500, s.error().what());
  }
  return {200, j, {}, {}};
}

ApiReply EvolutionApi::get_file(const std::string& run, const std::string& leaf, const std::string& raw_target) {
  if (!JobManager::valid_id(run)) return error(404, "no run '" + run + "'");
  const size_t dot = leaf.rfind('.');
  const std::string stem = dot == std::string::npos ? leaf : leaf.substr(0, dot);
  const std::string ext = dot == std::string::npos ? "" : leaf.substr(dot + 1);
  if ((ext != "glb" && ext != "png") || stem.empty() || stem.size() > 7 ||
      !std::all_of(stem.begin(), stem.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return error(404, "no file '" + leaf + "' (ID.glb or ID.png)");
  auto st = read_evolve_state(runs_ / run);
  if (!st) return error(404, "no run '" + run + "'");
  const int id = std::stoi(stem);
  auto it = std::find_if(st->records.begin(), st->records.end(), [&](const EvolveRecord& r) { return r.id == id; });
  if (it == st->records.end()) return error(404, "no shape " + stem + " in run '" + run + "'");
  std::string rel = it->file;
  if (ext == "png") {
    if (it->generation == 0) return error(404, "inputs have no thumbnail");
    rel = rel.substr(0, rel.size() - 4) + ".png";
  }
  // The state names the file, but the file itself may have been replaced by a link elsewhere.
  PathCheck pc = resolve_under(runs_ / run, raw_target, rel);
  if (pc.status != 200) return error(pc.status, leaf + ": " + pc.message);
  ApiReply r;
  r.file = pc.file;
  return r;
}

ApiReply EvolutionApi::current_shape_glb(int id, const std::string& raw_target, std::string* name) {
  const std::string run = current_run();
  if (run.empty()) return error(409, "no evolution yet: no suggestion " + std::to_string(id));
  ApiReply r = get_file(run, std::to_string(id) + ".glb", raw_target);
  if (r.file.empty() || !name) return r;
  if (auto st = read_evolve_state(runs_ / run))
    for (const auto& rec : st->records)
      if (rec.id == id) *name = rec.name;
  return r;
}

}  // namespace chimera::studio
