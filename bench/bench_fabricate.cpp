// SPDX-License-Identifier: GPL-3.0-or-later
// Fabricate stage timing: the ingested Fox, midpoint-subdivided to ~15k or ~62k triangles (weights
// interpolated), three key poses of its Survey clip; prints each step's seconds and share.
// Usage: bench_fabricate [subdivisions=2]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>

#include "chimera/fabricate/fabricate_model.hpp"
#include "chimera/ingest/ingest_character.hpp"
#include "chimera/io/load.hpp"

using namespace chimera;

namespace {
// Each triangle into four at its edge midpoints; weights of a midpoint are its ends' mean.
void subdivide(RiggedModel& m) {
  const Mesh& in = m.mesh;
  std::map<std::pair<int, int>, int> mid;
  std::vector<Eigen::Vector3d> P;
  std::vector<std::vector<Influence>> W;
  const auto top = top_influences(m.weights, 8);
  for (int i = 0; i < in.V.rows(); ++i) {
    P.push_back(in.V.row(i).transpose());
    W.push_back(top[i]);
  }
  auto midpoint = [&](int a, int b) {
    auto k = std::minmax(a, b);
    auto it = mid.find(k);
    if (it != mid.end()) return it->second;
    P.push_back((P[a] + P[b]) / 2);
    std::vector<Influence> w;
    for (auto x : W[a]) w.push_back({x.joint, x.weight / 2});
    for (auto x : W[b]) w.push_back({x.joint, x.weight / 2});
    W.push_back(w);
    return mid[k] = static_cast<int>(P.size()) - 1;
  };
  std::vector<Eigen::Vector3i> T;
  for (int f = 0; f < in.F.rows(); ++f) {
    const int a = in.F(f, 0), b = in.F(f, 1), c = in.F(f, 2);
    const int ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
    T.push_back({a, ab, ca});
    T.push_back({b, bc, ab});
    T.push_back({c, ca, bc});
    T.push_back({ab, bc, ca});
  }
  Mesh out;
  out.V.resize(P.size(), 3);
  for (size_t i = 0; i < P.size(); ++i) out.V.row(i) = P[i].transpose();
  out.F.resize(T.size(), 3);
  for (size_t i = 0; i < T.size(); ++i) out.F.row(i) = T[i].transpose();
  m.mesh = out;
  m.weights = make_weights(static_cast<int>(P.size()), m.skeleton.size(), W);
}
}  // namespace

int main(int argc, char** argv) {
  const int levels = argc > 1 ? std::atoi(argv[1]) : 2;
  auto loaded = io::load_model(std::string(CHIMERA_DATA_DIR) + "/fox/Fox.glb");
  if (!loaded) return std::fprintf(stderr, "%s\n", loaded.error().what().c_str()), 1;
  auto in = ingest_character(*loaded);
  if (!in) return std::fprintf(stderr, "%s\n", in.error().what().c_str()), 1;
  RiggedModel m = in->model;
  for (int i = 0; i < levels; ++i) subdivide(m);
  const Clip* c = m.find_clip("Survey");
  const auto t0 = std::chrono::steady_clock::now();
  FabricateOptions o;
  o.height_mm = 160;  // the Fox's lower legs hold a 2 mm ball from about 150 mm up
  auto r = fabricate_model(m, clip_poses(m, *c, 3), o);
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!r) return std::fprintf(stderr, "fabricate: %s\n", r.error().what().c_str()), 1;
  std::printf("fox x%d: %d triangles, %zu pieces, 3 poses: %.2f s total\n", levels, m.mesh.num_faces(), r->pieces.size(), total);
  for (const auto& [step, s] : r->timings) std::printf("  %-14s %7.3f s  %5.1f%%\n", step.c_str(), s, 100 * s / total);
  return 0;
}
