// SPDX-License-Identifier: GPL-3.0-or-later
// One generation of set evolution (issue 5): 12 suggestions from two ~20k-triangle characters
// (tests/shared's capsule humanoid and quadruped, meshed finely and ingested like any entry),
// the tools run in parallel on --threads threads (budget: 2 s on this 2-core machine), then the
// 12 thumbnails rendered (timed separately), then a check run of each tool alone.
//
//   bench_evolve [--threads N] [--count K] [--triangles T] [--json FILE]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "../tests/shared/capsule_characters.hpp"
#include "chimera/evolve/evolve_set.hpp"
#include "chimera/evolve/render_thumbnail.hpp"
#include "chimera/ingest/ingest_character.hpp"

using namespace chimera;
using Clock = std::chrono::steady_clock;

namespace {

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// Ingested capsule character with about `triangles` faces (the grid step scales as 1/sqrt).
Result<RiggedModel> character(bool humanoid, int triangles) {
  const auto caps = humanoid ? test_shapes::stick_humanoid() : test_shapes::stick_quadruped();
  double h = humanoid ? 0.03 : 0.02;
  Mesh m = test_shapes::mesh_capsules(caps, h);
  h *= std::sqrt(double(m.num_faces()) / triangles);
  m = test_shapes::mesh_capsules(caps, h);
  RiggedModel in;
  in.mesh = std::move(m);
  in.meta.name = humanoid ? "humanoid" : "quadruped";
  IngestOptions o;
  o.character_class = humanoid ? CharacterClass::Humanoid : CharacterClass::Quadruped;
  auto r = ingest_character(in, o);
  if (!r) return r.error();
  r->model.meta.name = in.meta.name;
  return std::move(r->model);
}

}  // namespace

int main(int argc, char** argv) {
  int threads = 2, count = 12, triangles = 20000;
  std::string json_path;
  nlohmann::json J;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--json")) json_path = argv[i + 1];
    if (!std::strcmp(argv[i], "--threads")) threads = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--count")) count = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--triangles")) triangles = std::atoi(argv[i + 1]);
  }
  EvolveOptions o;
  o.count = count;
  o.threads = threads;
  o.seed = 1;
  std::vector<Individual> inputs(2);
  for (int k = 0; k < 2; ++k) {
    const auto t0 = Clock::now();
    auto m = character(k == 0, triangles);
    if (!m) {
      std::fprintf(stderr, "bench_evolve: ingest failed: %s\n", m.error().what().c_str());
      return 1;
    }
    inputs[k].id = k;
    inputs[k].name = m->meta.name;
    inputs[k].model = std::move(*m);
    score_individual(inputs[k], o);
    std::printf("%s: %d triangles, %d joints, %zu parts (ingest %.2f s, not timed below)\n", inputs[k].name.c_str(),
                inputs[k].model.mesh.num_faces(), inputs[k].model.skeleton.size(), inputs[k].model.meta.parts.size(),
                seconds_since(t0));
    J["inputs"].push_back({{"name", inputs[k].name}, {"triangles", inputs[k].model.mesh.num_faces()},
                           {"joints", inputs[k].model.skeleton.size()}, {"parts", inputs[k].model.meta.parts.size()}});
  }
  std::vector<const Individual*> pop{&inputs[0], &inputs[1]};
  const auto t0 = Clock::now();
  const std::clock_t c0 = std::clock();
  auto g = evolve_generation(pop, 1, 2, o);
  const double gen_s = seconds_since(t0);
  // Process CPU time over all threads: on a shared machine wall time also counts other jobs.
  const double gen_cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
  if (!g) {
    std::fprintf(stderr, "bench_evolve: %s\n", g.error().what().c_str());
    return 1;
  }
  std::printf("generation of %zu suggestions on %d threads: %.2f s wall, %.2f s CPU (%d candidates tried, %d failed, %d implausible), "
              "diversity %.4f\n",
              g->suggestions.size(), threads, gen_s, gen_cpu, g->candidates, g->failed, g->implausible, g->diversity);
  for (const auto& f : g->failures) std::printf("  failed: %s\n", f.c_str());
  J["threads"] = threads;
  J["count"] = count;
  J["suggestions"] = g->suggestions.size();
  J["generation_s"] = gen_s;
  J["generation_cpu_s"] = gen_cpu;
  J["candidates"] = g->candidates;
  J["failed"] = g->failed;
  J["implausible"] = g->implausible;
  J["diversity"] = g->diversity;
  const auto t1 = Clock::now();
  size_t png_bytes = 0;
  for (const auto& x : g->suggestions) {
    auto png = render_thumbnail(x.model);
    if (!png) {
      std::fprintf(stderr, "bench_evolve: %s\n", png.error().what().c_str());
      return 1;
    }
    png_bytes += png->size();
  }
  const double render_s = seconds_since(t1);
  std::printf("rendering %zu thumbnails (256x256, OSMesa): %.2f s (%.0f ms each, %zu PNG bytes)\n",
              g->suggestions.size(), render_s, 1000 * render_s / g->suggestions.size(), png_bytes);
  J["thumbnails_s"] = render_s;
  J["tools"] = nlohmann::json::array();
  // Each tool alone, one thread: where the time goes.
  for (const auto& c : enumerate_candidates(pop, o.max_parent_faces)) {
    static std::set<std::string> seen;
    if (!seen.insert(c.tool).second) continue;
    const auto t2 = Clock::now();
    auto r = apply_candidate(pop, c, o);
    const double tool_s = seconds_since(t2);
    double check_s = 0;
    if (r) {
      const auto t3 = Clock::now();
      (void)check_tool_result(r->model);
      check_s = seconds_since(t3);
    }
    std::printf("  %-8s %-8s %s: %.3f s, of which the whole-result check (self-intersection) about %.3f s%s\n",
                c.tool.c_str(), c.label.c_str(), pop[c.a]->name.c_str(), tool_s, check_s,
                r ? "" : (" (failed: " + r.error().what() + ")").c_str());
    J["tools"].push_back({{"tool", c.tool}, {"label", c.label}, {"parent", pop[c.a]->name}, {"s", tool_s},
                          {"check_s", check_s}, {"ok", bool(r)}});
  }
  if (!json_path.empty()) {
    std::ofstream f(json_path);
    f << J.dump(1) << '\n';
    if (!f) return std::fprintf(stderr, "bench_evolve: cannot write %s\n", json_path.c_str()), 1;
  }
  return 0;
}
