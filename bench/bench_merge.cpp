// SPDX-License-Identifier: GPL-3.0-or-later
// Timings of the whole merge (issue 4): two 20k-triangle characters merged, surface, skeleton and
// weights together (I/O excluded; budget 50 ms); the local weights update against the full solve
// (at least 10 times faster); and how the bridge grows with m n and the merge with mesh size,
// written as CSV for docs/merge_scaling.png (bench/plot_merge_scaling.py).
//
//   bench_merge [--csv FILE] [--json FILE] [--repeat N]
//
// Plain timing rather than Google Benchmark: each configuration needs its fixtures rigged by a
// full bone heat first, and the CSV carries per-stage times from MergeReport.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "../tests/merge/rigged_shapes.hpp"
#include "chimera/merge/bridge_triangulation.hpp"
#include "chimera/merge/merge_models.hpp"
#include "bench_shapes.hpp"

using namespace chimera;
using chimera::bench::wavy_loop;

namespace {

using Clock = std::chrono::steady_clock;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

struct MergeTiming {
  int main_faces = 0, part_faces = 0, m = 0, n = 0, vertices = 0;
  double total = 0, surface = 0, skeleton = 0, weights = 0;  // medians, ms
  double total_min = 0;
  double cpu = 0;  // median CPU ms of all threads: on a shared machine wall time counts other jobs
  MergeReport last;
  bool ok = false;
};

// weights: carry + BVH + dirty flood + local bone heat.
double weights_ms(const MergeReport& r) { return r.carry_ms + r.occluder_ms + r.dirty_ms + r.heat_ms; }

MergeTiming time_merge(int km, int rings_m, int kp, int rings_p, int repeat, bool compare) {
  MergeTiming t;
  const test::RiggedTube main = test::body(km, 3.0, -0.15, rings_m);
  const test::RiggedTube part = test::head(kp, 1.5, 0.3, rings_p);
  if (!main.model.rigged() || !part.model.rigged()) return t;
  t.main_faces = main.model.mesh.num_faces();
  t.part_faces = part.model.mesh.num_faces();
  t.m = km;
  t.n = kp;
  std::vector<double> total, surface, skeleton, weights, cpu;
  (void)merge_models(main.model, main.loop, part.model, part.loop);  // warm-up: allocator, TBB threads
  for (int i = 0; i < repeat; ++i) {
    const auto t0 = Clock::now();
    const std::clock_t c0 = std::clock();
    auto r = merge_models(main.model, main.loop, part.model, part.loop);
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    cpu.push_back(1000.0 * double(std::clock() - c0) / CLOCKS_PER_SEC);
    if (!r.ok()) {
      std::fprintf(stderr, "merge failed: %s\n", r.error().what().c_str());
      return t;
    }
    total.push_back(ms);
    surface.push_back(r->report.surface_ms);
    skeleton.push_back(r->report.skeleton_ms);
    weights.push_back(weights_ms(r->report));
    t.last = r->report;
    t.vertices = r->model.mesh.num_vertices();
  }
  if (compare) {
    MergeOptions opts;
    opts.compare_full = true;
    auto r = merge_models(main.model, main.loop, part.model, part.loop, opts);
    if (r.ok()) t.last = r->report;
  }
  t.total = median(total);
  t.total_min = *std::min_element(total.begin(), total.end());
  t.cpu = median(cpu);
  t.surface = median(surface);
  t.skeleton = median(skeleton);
  t.weights = median(weights);
  t.ok = true;
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  std::string csv = std::string(CHIMERA_DATA_DIR) + "/../docs/merge_scaling.csv";
  int repeat = 7;
  std::string json_path;
  nlohmann::json J;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--csv") && i + 1 < argc) csv = argv[++i];
    else if (!std::strcmp(argv[i], "--json") && i + 1 < argc) json_path = argv[++i];
    else if (!std::strcmp(argv[i], "--repeat") && i + 1 < argc) repeat = std::max(1, std::atoi(argv[++i]));
    else {
      std::fprintf(stderr, "usage: %s [--csv FILE] [--json FILE] [--repeat N]\n", argv[0]);
      return 2;
    }
  }
  std::ofstream out(csv);
  if (!out) {
    std::fprintf(stderr, "cannot write %s\n", csv.c_str());
    return 1;
  }
  out << "series,m,n,mn,faces,total_ms,surface_ms,skeleton_ms,weights_ms,region_vertices,full_ms,speedup\n";

  // 1. The budget case: two ~20k-triangle characters, loops of 100 and 80 vertices.
  const MergeTiming big = time_merge(100, 100, 80, 125, repeat, true);
  if (!big.ok) return 1;
  const MergeReport& b = big.last;
  std::printf("## Two 20k-triangle characters (%d + %d faces, loops %d x %d), median of %d\n\n", big.main_faces,
              big.part_faces, big.m, big.n, repeat);
  std::printf("| stage | ms |\n|---|---|\n");
  std::printf("| surface (bridge, refine, smooth, intersection test) | %.2f |\n", big.surface);
  std::printf("| skeleton | %.3f |\n", big.skeleton);
  std::printf("| weights (carry %.2f, BVH %.2f, dirty flood %.2f, local bone heat %.2f) | %.2f |\n", b.carry_ms,
              b.occluder_ms, b.dirty_ms, b.heat_ms, big.weights);
  std::printf("| **total** (budget 50) | **%.2f** (fastest run %.2f) |\n\n", big.total, big.total_min);
  std::printf("Local update: region %d of %d vertices, %zu dirty joints, %.2f ms (flood + local solve); full bone "
              "heat %.2f ms; speed-up %.1fx (target >= 10); max |dW| %.4f, mean %.5f in the region\n\n",
              b.region_vertices, big.vertices, b.dirty_joints.size(), b.dirty_ms + b.heat_ms,
              b.full_ms, b.speedup, b.max_difference, b.mean_difference);
  std::printf("Carried weights against the full solve in the region: max %.4f, mean %.5f; outside the region: max "
              "%.4f, mean %.5f\n\n",
              b.carried_max_difference, b.carried_mean_difference, b.outside_max_difference, b.outside_mean_difference);

  J["repeat"] = repeat;
  J["budget"] = {{"main_faces", big.main_faces}, {"part_faces", big.part_faces}, {"m", big.m}, {"n", big.n},
                 {"total_ms", big.total}, {"fastest_ms", big.total_min}, {"cpu_ms", big.cpu}, {"surface_ms", big.surface},
                 {"skeleton_ms", big.skeleton}, {"weights_ms", big.weights}, {"carry_ms", b.carry_ms},
                 {"occluder_ms", b.occluder_ms}, {"dirty_ms", b.dirty_ms}, {"heat_ms", b.heat_ms},
                 {"region_vertices", b.region_vertices}, {"vertices", big.vertices},
                 {"dirty_joints", b.dirty_joints.size()}, {"local_ms", b.dirty_ms + b.heat_ms},
                 {"full_ms", b.full_ms}, {"speedup", b.speedup}, {"max_difference", b.max_difference},
                 {"mean_difference", b.mean_difference}};
  J["surface_variants"] = nlohmann::json::array();
  J["bridge"] = nlohmann::json::array();
  J["mesh"] = nlohmann::json::array();
  // Where the surface time goes: the same surface merge without some of its steps.
  {
    const test::RiggedTube main = test::body(100, 3.0, -0.15, 100);
    const test::RiggedTube part = test::head(80, 1.5, 0.3, 125);
    std::printf("| surface merge variant | ms |\n|---|---|\n");
    for (int variant = 0; variant < 4; ++variant) {
      SurfaceMergeOptions so;
      const char* name = "all steps";
      if (variant == 1) so.check_intersections = false, name = "no intersection test";
      if (variant == 2) so.refine = so.smooth = false, name = "no refinement, no smoothing";
      if (variant == 3) so.refine = so.smooth = so.check_intersections = false, name = "bridge only";
      std::vector<double> ts;
      for (int i = 0; i < repeat; ++i) {
        const auto t0 = Clock::now();
        auto r = surface_merge(main.model.mesh, main.loop, part.model.mesh, part.loop, so);
        ts.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
        if (!r.ok()) return 1;
      }
      std::printf("| %s | %.2f |\n", name, median(ts));
      J["surface_variants"].push_back({{"variant", name}, {"ms", median(ts)}});
    }
    std::printf("\n");
  }
  out << "budget," << big.m << ',' << big.n << ',' << big.m * big.n << ',' << big.main_faces + big.part_faces << ','
      << big.total << ',' << big.surface << ',' << big.skeleton << ',' << big.weights << ',' << b.region_vertices << ','
      << b.full_ms << ',' << b.speedup << '\n';

  // 2. Bridge time against m n.
  std::printf("## Bridge triangulation against loop length\n\n| m | n | m n | ms |\n|---|---|---|---|\n");
  const std::vector<std::pair<int, int>> loops{{10, 200}, {25, 25}, {50, 50}, {100, 100}, {141, 141},
                                               {200, 200}, {283, 283}, {400, 400}};
  for (const auto& [m, n] : loops) {
    const BridgeLoop P = wavy_loop(m, 0.0, 1.0, true), Q = wavy_loop(n, 0.3, 0.9, false);
    std::vector<double> ts;
    for (int i = 0; i < std::max(repeat, 5); ++i) {
      const auto t0 = Clock::now();
      auto r = bridge_triangulation(P, Q);
      ts.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
      if (!r.ok()) return 1;
    }
    const double ms = median(ts);
    std::printf("| %d | %d | %d | %.3f |\n", m, n, m * n, ms);
    J["bridge"].push_back({{"m", m}, {"n", n}, {"mn", m * n}, {"ms", ms}});
    out << "bridge," << m << ',' << n << ',' << m * n << ",0," << ms << ",,,,,,\n";
  }

  // 3. Whole merge against mesh size, loops fixed at 64 x 48 vertices.
  std::printf("\n## Whole merge against mesh size (loops 64 x 48)\n\n| faces (main + part) | total ms | fastest | "
              "surface | skeleton | weights | region |\n|---|---|---|---|---|---|---|\n");
  for (int rings : {10, 20, 40, 80, 160}) {
    const MergeTiming t = time_merge(64, rings, 48, rings * 4 / 3, repeat, false);
    if (!t.ok) return 1;
    std::printf("| %d | %.2f | %.2f | %.2f | %.3f | %.2f | %d |\n", t.main_faces + t.part_faces, t.total, t.total_min, t.surface,
                t.skeleton, t.weights, t.last.region_vertices);
    J["mesh"].push_back({{"faces", t.main_faces + t.part_faces}, {"m", t.m}, {"n", t.n}, {"total_ms", t.total},
                         {"fastest_ms", t.total_min}, {"surface_ms", t.surface}, {"skeleton_ms", t.skeleton},
                         {"weights_ms", t.weights}, {"region_vertices", t.last.region_vertices}});
    out << "mesh," << t.m << ',' << t.n << ',' << t.m * t.n << ',' << t.main_faces + t.part_faces << ',' << t.total
        << ',' << t.surface << ',' << t.skeleton << ',' << t.weights << ',' << t.last.region_vertices << ",,\n";
  }
  std::printf("\nCSV: %s\n", csv.c_str());
  if (!json_path.empty()) {
    std::ofstream f(json_path);
    f << J.dump(1) << '\n';
    if (!f) return std::fprintf(stderr, "bench_merge: cannot write %s\n", json_path.c_str()), 1;
  }
  return 0;
}
