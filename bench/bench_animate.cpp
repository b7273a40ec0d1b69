// SPDX-License-Identifier: GPL-3.0-or-later
// Sampling 100 poses of a 20k-triangle creature, skinning included (issue 6 budget: 50 ms), with
// linear blend and dual-quaternion skinning; and making the clips themselves.
#include <benchmark/benchmark.h>

#include <cstdio>

#include "../tests/animate/synthetic_rigs.hpp"
#include "chimera/animate/dual_quaternion_skinning.hpp"
#include "chimera/animate/gait.hpp"
#include "chimera/core/skinning.hpp"

using namespace chimera;

namespace {

// A six-legged, winged creature meshed finely enough for >= 20k triangles, each vertex weighted
// to its two nearest bones (inverse-distance), as bone heat weights look near joints.
const RiggedModel& creature20k() {
  static RiggedModel m = [] {
    test::CreatureSpec spec;
    spec.leg_pairs = 3;
    spec.wings = true;
    RiggedModel r = test::creature(spec);
    // The coarsest grid that gives 20k triangles (a finer one only overshoots).
    double h = 0.08;
    for (;; h *= 0.97) {
      test::add_capsule_skin(r, 0.08, h);
      if (r.mesh.num_faces() >= 20000) break;
    }
    const auto G = rest_global_transforms(r.skeleton);
    std::vector<Eigen::Triplet<double>> trip;
    for (int v = 0; v < r.mesh.num_vertices(); ++v) {
      double d1 = 1e300, d2 = 1e300;
      int j1 = 0, j2 = 0;
      for (int j = 0; j < r.skeleton.size(); ++j) {
        const int p = r.skeleton.joints[j].parent;
        if (p < 0) continue;
        const test_shapes::Capsule c{G[p].block<3, 1>(0, 3), G[j].block<3, 1>(0, 3), 0.0, ""};
        const double d = std::max(test_shapes::capsule_distance(c, r.mesh.V.row(v).transpose()), 1e-6);
        if (d < d1) d2 = d1, j2 = j1, d1 = d, j1 = p;
        else if (d < d2) d2 = d, j2 = p;
      }
      const double w1 = (1 / d1) / (1 / d1 + 1 / d2);
      trip.emplace_back(v, j1, w1);
      if (j2 != j1) trip.emplace_back(v, j2, 1 - w1);
      else trip.back() = Eigen::Triplet<double>(v, j1, 1.0);
    }
    r.weights = SkinWeights(r.mesh.num_vertices(), r.skeleton.size());
    r.weights.setFromTriplets(trip.begin(), trip.end());
    r.weights.makeCompressed();
    auto g = gait(r);
    if (g) r.clips.push_back(g->clip);
    std::printf("creature: %d vertices, %d triangles, %d joints\n", r.mesh.num_vertices(), r.mesh.num_faces(), r.skeleton.size());
    return r;
  }();
  return m;
}

void sample_100(benchmark::State& state, SkinningMethod method) {
  const RiggedModel& m = creature20k();
  const Clip& c = m.clips.front();
  const double D = c.duration();
  double sink = 0;
  for (auto _ : state) {
    for (int i = 0; i < 100; ++i) {
      const MatrixX3d V = pose_vertices(m, sample_clip(m.skeleton, c, D * i / 100), method);
      sink += V(0, 0);
    }
    benchmark::DoNotOptimize(sink);
  }
  state.counters["triangles"] = m.mesh.num_faces();
}

void BM_Sample100PosesLBS(benchmark::State& s) { sample_100(s, SkinningMethod::Linear); }
void BM_Sample100PosesDQS(benchmark::State& s) { sample_100(s, SkinningMethod::DualQuaternion); }

void BM_GaitClip(benchmark::State& state) {
  const RiggedModel& m = creature20k();
  for (auto _ : state) benchmark::DoNotOptimize(gait(m));
}

}  // namespace

BENCHMARK(BM_Sample100PosesLBS)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Sample100PosesDQS)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GaitClip)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
