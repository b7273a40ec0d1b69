// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Set evolution (paper section 6, after Xu et al. 2012, "Fit and Diverse"): each generation
// applies the four tools to the current set, as crossover between two shapes (replace, combine,
// insert with a donor) and as mutation of one (increase), drops failures and implausible
// results, and returns K suggestions chosen greedily for fitness and diversity together.
// Deterministic for a seed: one std::mt19937_64 per generation seeded from (seed, generation),
// candidates in a fixed order, merges run in parallel into fixed slots.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "chimera/core/model.hpp"
#include "chimera/core/status.hpp"
#include "chimera/evolve/increase_part.hpp"
#include "chimera/evolve/plausibility.hpp"
#include "chimera/evolve/shape_descriptor.hpp"
#include "chimera/evolve/tool_checks.hpp"

namespace chimera {

struct Individual {
  int id = -1;
  int generation = 0;        // 0 for the initial set
  std::vector<int> parents;  // ids; empty for the initial set
  std::string tool = "input";
  std::vector<std::string> parts;  // labels the tool moved
  std::string detail;
  std::string name;  // repository entry name for inputs, "sID" for suggestions
  RiggedModel model;
  ShapeDescriptor descriptor;
  Plausibility plausible;
  // 1 for a shape the user selected; an offspring inherits preference_decay times its best
  // parent's. Fitness = fitness_weight * preference + (1 - fitness_weight) * plausibility.
  double preference = 0;
  double fitness = 0;
};

// One application of a tool: indices into the population.
struct Candidate {
  std::string tool;  // replace, increase, combine, insert
  int a = -1;        // main / lower body / the shape increased
  int b = -1;        // donor / upper body; -1 for increase
  std::string label;
  int copies = 0;  // increase: 1 or 2
};

struct EvolveOptions {
  int count = 12;  // K suggestions per generation
  std::uint64_t seed = 1;
  // Candidates tried per round, as a multiple of count; a second and third round run when too
  // few survive. Ours: about a third of the bundled characters' merges fail or are implausible.
  double candidates_per_suggestion = 2.0;
  int max_rounds = 3;
  int threads = 2;
  // Parents are drawn with weight preferred_weight for a shape with preference > 0, 1 otherwise
  // (a pair: the product). Ours: ten times, so most offspring of a steered generation descend
  // from the user's picks while the rest still explores.
  double preferred_weight = 10.0;
  double preference_decay = 0.7;
  double fitness_weight = 0.5;
  // Greedy selection maximizes lambda * fitness + (1 - lambda) * distance to the chosen set.
  double lambda = 0.5;
  double min_plausibility = 0.25;  // results below are dropped as implausible
  // Evolution stops after a generation whose diversity (mean pairwise descriptor distance of the
  // suggestions) falls below this. Ours: see docs/EVOLVE.md.
  double min_diversity = 0.03;
  // Shapes with more faces are not used as parents: merges grow shapes, and a few generations of
  // increase would otherwise make suggestions of millions of faces.
  int max_parent_faces = 120000;
  ToolOptions tools;
  IncreaseOptions increase;
  DescriptorOptions descriptor;
  PlausibilityOptions plausibility;
  // Called from the calling thread as candidates finish (done, total).
  std::function<void(int, int)> progress;
  // Polled from every worker before each tool application; once true, evolve_generation stops
  // and returns an Internal error "cancelled" (the studio's cancel button).
  std::function<bool()> cancelled;
};

struct GenerationResult {
  std::vector<Individual> suggestions;  // ids next_id, next_id + 1, ... in selection order
  double diversity = 0;                 // mean pairwise descriptor distance of the suggestions
  int candidates = 0, failed = 0, implausible = 0;
  std::vector<std::string> failures;  // "tool label a b: reason", for the report
  double merge_seconds = 0;           // wall time of the tools (in parallel) and descriptors
};

// Every tool application the population allows, in a fixed order.
std::vector<Candidate> enumerate_candidates(const std::vector<const Individual*>& population, int max_parent_faces);

// Runs one tool on the population; the individual's lineage fields are filled, not its id.
Result<Individual> apply_candidate(const std::vector<const Individual*>& population, const Candidate& c,
                                   const EvolveOptions& opts);

// Greedy K of `pool` (indices) maximizing lambda * fitness + (1 - lambda) * min distance to those
// already chosen; the first is the fittest. Ties go to the lower index.
std::vector<int> select_diverse(const std::vector<Individual>& pool, int k, double lambda, const DescriptorOptions& d);

// Mean pairwise descriptor distance.
double set_diversity(const std::vector<Individual>& set, const DescriptorOptions& d);

// One generation from `population` (individuals with their descriptors and preferences).
Result<GenerationResult> evolve_generation(const std::vector<const Individual*>& population, int generation,
                                           int next_id, const EvolveOptions& opts);

// Fills descriptor, plausibility and fitness of an individual from its model and preference.
void score_individual(Individual& x, const EvolveOptions& opts);

}  // namespace chimera
