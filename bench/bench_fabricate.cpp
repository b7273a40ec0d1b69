// SPDX-License-Identifier: GPL-3.0-or-later
// Fabricate stage timing: the ingested Fox (three key poses of its Survey clip) or CesiumMan (of
// animate's standing clip), midpoint-subdivided (weights interpolated); prints each step's seconds
// and share.
// Usage: bench_fabricate [SUBDIVISIONS] [--character fox|cesium_man] [--height-mm H] [--json FILE]
//   SUBDIVISIONS: default 2 for the Fox (15k triangles), 1 for CesiumMan (20k). The JSON adds the
//   balance margins per pose.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "chimera/animate/survey_motion.hpp"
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
  int levels = -1;  // default per character, below
  std::string json_path, character = "fox";
  double height = 0;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--json") && i + 1 < argc) json_path = argv[++i];
    else if (!std::strcmp(argv[i], "--character") && i + 1 < argc) character = argv[++i];
    else if (!std::strcmp(argv[i], "--height-mm") && i + 1 < argc) height = std::atof(argv[++i]);
    else levels = std::atoi(argv[i]);
  }
  // fox: the Fox with its Survey clip, subdivided `levels` times (2: 15k triangles). cesium_man:
  // CesiumMan subdivided once (20k triangles, the creature size) and posed by animate's
  // standing clip (survey_motion), as `chimera animate --survey` does.
  const bool human = character == "cesium_man";
  if (!human && character != "fox") return std::fprintf(stderr, "--character fox|cesium_man\n"), 2;
  if (levels < 0) levels = human ? 1 : 2;
  auto loaded = io::load_model(std::string(CHIMERA_DATA_DIR) + (human ? "/cesium_man/CesiumMan.glb" : "/fox/Fox.glb"));
  if (!loaded) return std::fprintf(stderr, "%s\n", loaded.error().what().c_str()), 1;
  auto in = ingest_character(*loaded);
  if (!in) return std::fprintf(stderr, "%s\n", in.error().what().c_str()), 1;
  RiggedModel m = in->model;
  for (int i = 0; i < levels; ++i) subdivide(m);
  if (human) {
    auto sv = survey_motion(m);
    if (!sv) return std::fprintf(stderr, "survey: %s\n", sv.error().what().c_str()), 1;
    m.clips.insert(m.clips.begin(), std::move(*sv));
  }
  const Clip* c = human ? &m.clips.front() : m.find_clip("Survey");
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();  // all threads: on a shared machine wall time counts other jobs
  FabricateOptions o;
  // The Fox's lower legs hold a 2 mm ball from about 150 mm up, CesiumMan's arms from about 180 mm.
  o.height_mm = height > 0 ? height : human ? 200 : 160;
  auto r = fabricate_model(m, clip_poses(m, *c, 3), o);
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double total_cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
  if (!r) return std::fprintf(stderr, "fabricate: %s\n", r.error().what().c_str()), 1;
  std::printf("%s x%d: %d triangles, %zu pieces, 3 poses: %.2f s total\n", character.c_str(), levels, m.mesh.num_faces(), r->pieces.size(), total);
  for (const auto& [step, s] : r->timings) std::printf("  %-14s %7.3f s  %5.1f%%\n", step.c_str(), s, 100 * s / total);
  for (size_t k = 0; k < r->balance.poses.size(); ++k) {
    const auto& p = r->balance.poses[k];
    std::printf("  pose %-10s margin %6.2f mm before carving, %6.2f after (best possible %.2f, needed %.1f)\n",
                k < r->pose_names.size() ? r->pose_names[k].c_str() : "?", p.margin_before, p.margin_after,
                p.target_margin, o.balance.min_margin);
  }
  if (!json_path.empty()) {
    nlohmann::json j;
    j["character"] = character;
    j["subdivisions"] = levels;
    j["triangles"] = m.mesh.num_faces();
    j["pieces"] = r->pieces.size();
    j["joints_kept"] = 0;
    for (const auto& fj : r->joints) j["joints_kept"] = j["joints_kept"].get<int>() + (fj.keep ? 1 : 0);
    j["poses"] = 3;
    j["height_mm"] = o.height_mm;
    j["total_s"] = total;
    j["total_cpu_s"] = total_cpu;
    j["steps"] = nlohmann::json::array();
    for (const auto& [step, s] : r->timings) j["steps"].push_back({{"step", step}, {"s", s}});
    j["balance"] = nlohmann::json::array();
    for (size_t k = 0; k < r->balance.poses.size(); ++k) {
      const auto& p = r->balance.poses[k];
      j["balance"].push_back({{"pose", k < r->pose_names.size() ? r->pose_names[k] : std::to_string(k)},
                              {"margin_before_mm", p.margin_before}, {"margin_after_mm", p.margin_after},
                              {"best_margin_mm", p.target_margin},
                              {"tilt_deg", k < r->tilt_deg.size() ? r->tilt_deg[k] : 0.0}});
    }
    j["min_margin_mm"] = o.balance.min_margin;
    j["failing_poses"] = r->balance.failing.size();
    j["carved_volume_mm3"] = r->balance.carved_volume;
    j["min_clearance_mm"] = r->min_clearance;
    j["min_wall_mm"] = r->min_wall;
    std::ofstream f(json_path);
    f << j.dump(1) << '\n';
    if (!f) return std::fprintf(stderr, "bench_fabricate: cannot write %s\n", json_path.c_str()), 1;
  }
  return 0;
}
