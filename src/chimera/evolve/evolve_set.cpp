// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/evolve/evolve_set.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <random>
#include <set>
#include <thread>

#include "chimera/evolve/combine_bodies.hpp"
#include "chimera/evolve/insert_part.hpp"
#include "chimera/evolve/replace_part.hpp"

namespace chimera {

namespace {

const std::vector<std::string> kExchangeable = {"head", "tail", "arm", "leg", "foreleg", "hindleg", "wing"};
const std::vector<std::string> kInsertable = {"wing", "tail", "arm"};
const std::vector<std::string> kTools = {"replace", "increase", "combine", "insert"};

// Label families of m's parts, in first-appearance order.
std::vector<std::string> families(const RiggedModel& m) {
  std::vector<std::string> out;
  for (const Part& p : m.meta.parts) {
    const std::string f = label_family(p.label);
    if (std::find(out.begin(), out.end(), f) == out.end()) out.push_back(f);
  }
  return out;
}

bool has(const std::vector<std::string>& v, const std::string& s) { return std::find(v.begin(), v.end(), s) != v.end(); }

double unit(std::mt19937_64& rng) { return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53; }

std::uint64_t generation_seed(std::uint64_t seed, int generation) {
  // splitmix64 of the pair: neighbouring seeds and generations get unrelated streams.
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * static_cast<std::uint64_t>(generation + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace

std::vector<Candidate> enumerate_candidates(const std::vector<const Individual*>& pop, int max_parent_faces) {
  std::vector<Candidate> out;
  const int n = static_cast<int>(pop.size());
  std::vector<std::vector<std::string>> fam(n);
  for (int i = 0; i < n; ++i) fam[i] = families(pop[i]->model);
  auto usable = [&](int i) { return pop[i]->model.mesh.num_faces() <= max_parent_faces; };
  for (int a = 0; a < n; ++a) {
    if (!usable(a)) continue;
    for (const auto& f : fam[a])
      if (has(kExchangeable, f))
        for (int copies = 1; copies <= 2; ++copies) out.push_back({"increase", a, -1, f, copies});
    for (int b = 0; b < n; ++b) {
      if (b == a || !usable(b)) continue;
      for (const auto& f : fam[a])
        if (has(kExchangeable, f) && has(fam[b], f)) out.push_back({"replace", a, b, f, 0});
      const CharacterClass ca = pop[a]->model.meta.character_class, cb = pop[b]->model.meta.character_class;
      if ((ca == CharacterClass::Quadruped || ca == CharacterClass::Bird) && cb == CharacterClass::Humanoid &&
          has(fam[b], "torso"))
        out.push_back({"combine", a, b, "torso", 0});
      for (const auto& f : kInsertable)
        if (has(fam[b], f) && !has(fam[a], f)) out.push_back({"insert", a, b, f, 0});
    }
  }
  return out;
}

void score_individual(Individual& x, const EvolveOptions& opts) {
  x.descriptor = shape_descriptor(x.model, opts.descriptor);
  x.plausible = plausibility(x.model, opts.plausibility);
  x.fitness = opts.fitness_weight * x.preference + (1 - opts.fitness_weight) * x.plausible.score;
}

Result<Individual> apply_candidate(const std::vector<const Individual*>& pop, const Candidate& c,
                                   const EvolveOptions& opts) {
  const RiggedModel& a = pop[c.a]->model;
  auto run = [&]() -> Result<ToolResult> {
    if (c.tool == "replace") return replace_part(a, pop[c.b]->model, c.label, opts.tools);
    if (c.tool == "combine") return combine_bodies(a, pop[c.b]->model, opts.tools);
    if (c.tool == "insert") return insert_part(a, pop[c.b]->model, c.label, opts.tools);
    if (c.tool == "increase") return increase_part(a, c.label, c.copies, opts.tools, opts.increase);
    return bad_input("", "unknown tool " + c.tool);
  };
  // The tools report bad input as values; anything thrown below them is ours.
  Result<ToolResult> r = bad_input("", "not run");
  try {
    r = run();
  } catch (const std::exception& e) {
    r = internal_error(a.meta.name, e.what());
  }
  if (!r) return r.error();
  Individual x;
  x.parents.push_back(pop[c.a]->id);
  double pref = pop[c.a]->preference;
  if (c.b >= 0) {
    x.parents.push_back(pop[c.b]->id);
    pref = std::max(pref, pop[c.b]->preference);
  }
  x.preference = opts.preference_decay * pref;
  x.tool = r->tool;
  x.parts = r->parts;
  x.detail = r->detail;
  x.model = std::move(r->model);
  score_individual(x, opts);
  return x;
}

std::vector<int> select_diverse(const std::vector<Individual>& pool, int k, double lambda, const DescriptorOptions& d) {
  const int n = static_cast<int>(pool.size());
  std::vector<int> chosen;
  std::vector<double> nearest(n, std::numeric_limits<double>::infinity());
  std::vector<bool> used(n, false);
  while (static_cast<int>(chosen.size()) < std::min(k, n)) {
    int best = -1;
    double best_score = -std::numeric_limits<double>::infinity();
    for (int i = 0; i < n; ++i) {
      if (used[i]) continue;
      const double s = chosen.empty() ? pool[i].fitness : lambda * pool[i].fitness + (1 - lambda) * nearest[i];
      if (s > best_score) {
        best_score = s;
        best = i;
      }
    }
    used[best] = true;
    chosen.push_back(best);
    for (int i = 0; i < n; ++i)
      if (!used[i]) nearest[i] = std::min(nearest[i], descriptor_distance(pool[i].descriptor, pool[best].descriptor, d));
  }
  return chosen;
}

double set_diversity(const std::vector<Individual>& set, const DescriptorOptions& d) {
  double sum = 0;
  int pairs = 0;
  for (size_t i = 0; i < set.size(); ++i)
    for (size_t j = i + 1; j < set.size(); ++j) {
      sum += descriptor_distance(set[i].descriptor, set[j].descriptor, d);
      ++pairs;
    }
  return pairs ? sum / pairs : 0.0;
}

Result<GenerationResult> evolve_generation(const std::vector<const Individual*>& pop, int generation, int next_id,
                                           const EvolveOptions& opts) {
  if (pop.empty()) return bad_input("", "empty population");
  if (opts.count < 1) return bad_input("", "--count must be at least 1");
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<Candidate> all = enumerate_candidates(pop, opts.max_parent_faces);
  if (all.empty()) return bad_input("", "no tool applies to this set (too few parts in common)");

  // Weighted sampling without replacement (Efraimidis-Spirakis keys log(u) / w), per tool, then
  // the tools interleaved so that every tool gets tried even when one has many more candidates.
  std::mt19937_64 rng(generation_seed(opts.seed, generation));
  auto weight = [&](int i) { return i < 0 ? 1.0 : (pop[i]->preference > 0 ? opts.preferred_weight : 1.0); };
  std::vector<std::vector<std::pair<double, int>>> by_tool(kTools.size());
  for (int i = 0; i < static_cast<int>(all.size()); ++i) {
    const double key = std::log(unit(rng)) / (weight(all[i].a) * weight(all[i].b));
    const size_t t = std::find(kTools.begin(), kTools.end(), all[i].tool) - kTools.begin();
    by_tool[t].push_back({key, i});
  }
  std::vector<int> order;
  for (auto& g : by_tool)
    std::sort(g.begin(), g.end(), [](const auto& x, const auto& y) { return x.first > y.first || (x.first == y.first && x.second < y.second); });
  for (size_t k = 0; order.size() < all.size(); ++k)
    for (auto& g : by_tool)
      if (k < g.size()) order.push_back(g[k].second);

  GenerationResult out;
  std::vector<Individual> pool;
  const int per_round = std::max(opts.count, static_cast<int>(std::ceil(opts.candidates_per_suggestion * opts.count)));
  size_t start = 0;
  for (int round = 0; round < opts.max_rounds && start < order.size() && static_cast<int>(pool.size()) < opts.count;
       ++round) {
    const size_t end = std::min(order.size(), start + per_round);
    const int m = static_cast<int>(end - start);
    std::vector<std::optional<Result<Individual>>> slots(m);
    std::atomic<int> next{0}, done{0};
    auto work = [&](bool report) {
      for (int i; !(opts.cancelled && opts.cancelled()) && (i = next.fetch_add(1)) < m;) {
        slots[i].emplace(apply_candidate(pop, all[order[start + i]], opts));
        const int d = done.fetch_add(1) + 1;
        if (report && opts.progress) opts.progress(out.candidates + d, out.candidates + m);
      }
    };
    std::vector<std::thread> workers;
    for (int t = 1; t < std::min(opts.threads, m); ++t) workers.emplace_back(work, false);
    work(true);
    for (auto& w : workers) w.join();
    if (opts.cancelled && opts.cancelled()) return internal_error("", "cancelled");
    for (int i = 0; i < m; ++i) {
      const Candidate& c = all[order[start + i]];
      Result<Individual>& r = *slots[i];
      if (!r) {
        ++out.failed;
        out.failures.push_back(c.tool + " " + c.label + " " + pop[c.a]->name + (c.b >= 0 ? " " + pop[c.b]->name : "") +
                               ": " + r.error().what());
      } else if (r->plausible.score < opts.min_plausibility) {
        ++out.implausible;
        out.failures.push_back(c.tool + " " + c.label + " " + pop[c.a]->name + (c.b >= 0 ? " " + pop[c.b]->name : "") +
                               ": implausible (" + std::to_string(r->plausible.score) + ")");
      } else {
        pool.push_back(std::move(r.value()));
      }
    }
    out.candidates += m;
    start = end;
  }
  if (pool.empty()) return bad_input("", "every tool application failed (" + std::to_string(out.failed) + " failed)");
  for (int i : select_diverse(pool, opts.count, opts.lambda, opts.descriptor)) {
    Individual x = std::move(pool[i]);
    x.id = next_id++;
    x.generation = generation;
    char name[32];
    std::snprintf(name, sizeof name, "s%03d", x.id);
    x.name = name;
    x.model.meta.name = name;
    out.suggestions.push_back(std::move(x));
  }
  out.diversity = set_diversity(out.suggestions, opts.descriptor);
  out.merge_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace chimera
