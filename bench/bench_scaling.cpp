// SPDX-License-Identifier: GPL-3.0-or-later
// How each stage's cost grows with triangle count (issue 9): ONE character (data/armadillo, 52k
// triangles, unrigged) decimated to the smallest size, then Loop-subdivided (x4 faces per level) to
// the others, so every size is the same surface. At each size, timed one run each (wall seconds):
// every ingest step (watertight, frame + class guess, rig, bone heat weights, segment, symmetry,
// check), a second standalone bone_heat() on the ingested mesh and skeleton, merge_part of the
// character's own left arm onto itself (cut, place, bridge, refine, local weights update), and, up to
// --fabricate-max triangles, fabricate_model of its rest pose (the motion: its automatic walk).
//
//   bench_scaling [--character FILE] [--sizes 5000,20000,80000,320000] [--fabricate-max N]
//                 [--merge-max N] [--merge-part LABEL] [--json FILE]
// Sizes are of the remeshed input; ingest adds or removes a few percent (its watertight step).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "chimera/animate/automatic_clip.hpp"
#include "chimera/fabricate/fabricate_model.hpp"
#include "chimera/ingest/ingest_character.hpp"
#include "chimera/io/load.hpp"
#include "chimera/merge/merge_part.hpp"
#include "chimera/rig/bone_heat.hpp"
#include "support/remesh.hpp"

using namespace chimera;
using Clock = std::chrono::steady_clock;
using nlohmann::json;

namespace {

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
double cpu_since(std::clock_t c) { return double(std::clock() - c) / CLOCKS_PER_SEC; }

std::vector<int> parse_sizes(const std::string& s) {
  std::vector<int> out;
  std::stringstream ss(s);
  for (std::string tok; std::getline(ss, tok, ',');)
    if (!tok.empty()) out.push_back(std::atoi(tok.c_str()));
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  std::string character = std::string(CHIMERA_DATA_DIR) + "/armadillo/armadillo.off", json_path;
  // The armadillo's arm is segmented at every size; its head is not always (at 20k the head's
  // faces went to the torso when this bench was written).
  std::string merge_label = "arm.L";
  std::vector<int> sizes{5000, 20000, 80000, 320000};
  // fabricate_model takes about 7 s at 15k triangles and grows faster than linearly (its measure
  // step checks every piece pairwise), so the 80k and 320k sizes would dominate `make bench`.
  int fabricate_max = 20000, merge_max = 1 << 30;
  // mm; at 120 to 300 the armadillo's neck joint (its head is not segmented at 20k) has no room for a ball
  double fabricate_height = 500;
  for (int i = 1; i < argc; ++i) {
    const bool more = i + 1 < argc;
    if (!std::strcmp(argv[i], "--character") && more) character = argv[++i];
    else if (!std::strcmp(argv[i], "--sizes") && more) sizes = parse_sizes(argv[++i]);
    else if (!std::strcmp(argv[i], "--fabricate-max") && more) fabricate_max = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--merge-max") && more) merge_max = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--fabricate-height-mm") && more) fabricate_height = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--merge-part") && more) merge_label = argv[++i];
    else if (!std::strcmp(argv[i], "--json") && more) json_path = argv[++i];
    else {
      std::fprintf(stderr, "usage: %s [--character FILE] [--sizes A,B,..] [--fabricate-max N] [--merge-max N] [--merge-part LABEL] [--json FILE]\n",
                   argv[0]);
      return 2;
    }
  }
  if (sizes.empty()) return std::fprintf(stderr, "bench_scaling: no sizes\n"), 2;
  std::sort(sizes.begin(), sizes.end());
  auto loaded = io::load_model(character);
  if (!loaded) return std::fprintf(stderr, "bench_scaling: %s\n", loaded.error().what().c_str()), 2;

  // Every size from one decimated base: size k is the base subdivided round(log4(size_k / size_0)) times.
  const auto t_remesh = Clock::now();
  auto base = bench::decimate_to(loaded->mesh, sizes[0]);
  if (!base) return std::fprintf(stderr, "bench_scaling: %s\n", base.error().what().c_str()), 1;
  std::printf("%s: %d triangles, decimated to %d (%.2f s)\n", character.c_str(), loaded->mesh.num_faces(),
              base->num_faces(), seconds_since(t_remesh));

  json out;
  out["character"] = character.substr(character.find_last_of('/') + 1);
  out["input_triangles"] = loaded->mesh.num_faces();
  out["fabricate_max"] = fabricate_max;
  out["merge_max"] = merge_max;
  out["merge_part"] = merge_label;
  out["sizes"] = json::array();
  for (const int target : sizes) {
    int levels = 0;
    while (base->num_faces() * (4 << (2 * levels)) <= target * 2) ++levels;  // nearest power of 4
    const auto t0 = Clock::now();
    auto mesh = bench::loop_subdivide(*base, levels);
    if (!mesh) return std::fprintf(stderr, "bench_scaling: %s\n", mesh.error().what().c_str()), 1;
    json row;
    row["target"] = target;
    row["triangles"] = mesh->num_faces();
    row["vertices"] = mesh->num_vertices();
    row["subdivisions"] = levels;
    row["remesh_s"] = seconds_since(t0);
    std::printf("== %d triangles (%d Loop levels)\n", mesh->num_faces(), levels);
    std::fflush(stdout);

    RiggedModel in;
    in.mesh = std::move(*mesh);
    in.meta = loaded->meta;
    const auto t1 = Clock::now();
    const std::clock_t c1 = std::clock();
    auto ing = ingest_character(in);
    row["ingest_s"] = seconds_since(t1);
    row["ingest_cpu_s"] = cpu_since(c1);
    if (!ing) {
      row["ingest_error"] = ing.error().what();
      std::printf("  ingest failed: %s\n", ing.error().what().c_str());
      out["sizes"].push_back(row);
      continue;
    }
    json steps = json::object();
    for (const auto& [step, s] : ing->report.seconds) steps[step] = s;
    row["ingest_steps"] = steps;
    const RiggedModel& m = ing->model;
    row["ingested_triangles"] = m.mesh.num_faces();
    row["joints"] = m.skeleton.size();
    std::printf("  ingest %.2f s (%d triangles out, %d joints)\n", row["ingest_s"].get<double>(), m.mesh.num_faces(),
                m.skeleton.size());
    std::fflush(stdout);

    {
      BoneHeatStats stats;
      const auto t2 = Clock::now();
      const std::clock_t c2 = std::clock();
      auto w = bone_heat(m.mesh.V, m.mesh.F, m.skeleton, {}, &stats);
      row["bone_heat_s"] = seconds_since(t2);
      row["bone_heat_cpu_s"] = cpu_since(c2);
      if (!w) row["bone_heat_error"] = w.error().what();
      std::printf("  bone heat %.2f s\n", row["bone_heat_s"].get<double>());
      std::fflush(stdout);
    }

    if (row["triangles"].get<int>() <= merge_max) {
      PartMergeOptions po;
      po.compare_naive = false;  // the naive zip is a report, not part of the merge
      const auto t3 = Clock::now();
      const std::clock_t c3 = std::clock();
      auto r = merge_part(m, m, merge_label, po);
      row["merge_s"] = seconds_since(t3);
      row["merge_cpu_s"] = cpu_since(c3);
      if (r) {
        const auto& st = r->steps.front();
        row["merge_loops"] = {st.main_loop_vertices, st.part_loop_vertices};
        row["merge_surface_ms"] = st.report.surface_ms;
        row["merge_weights_ms"] = st.report.carry_ms + st.report.occluder_ms + st.report.dirty_ms + st.report.heat_ms;
        row["merge_triangles"] = r->model.mesh.num_faces();
      } else {
        row["merge_error"] = r.error().what();
      }
      std::printf("  merge (own %s) %.2f s%s\n", merge_label.c_str(), row["merge_s"].get<double>(),
                  r ? "" : (" failed: " + r.error().what()).c_str());
      std::fflush(stdout);
    }

    if (row["triangles"].get<int>() <= fabricate_max) {
      auto clip = automatic_clip(m);
      if (!clip) {
        row["fabricate_error"] = clip.error().what();
      } else {
        const auto t4 = Clock::now();
        const std::clock_t c4 = std::clock();
        FabricateOptions fo;
        fo.height_mm = fabricate_height;
        // Balanced and printed: the rest pose only (the armadillo's walk poses tip over at some
        // sizes, and an error would leave no timings); the walk still decides joint types and rho.
        PoseSet ps = clip_poses(m, clip->clip, 3);
        ps.key = {rest_pose(m.skeleton)};
        ps.names = {"rest"};
        auto r = fabricate_model(m, ps, fo);
        row["fabricate_s"] = seconds_since(t4);
        row["fabricate_cpu_s"] = cpu_since(c4);
        if (r) {
          json ft = json::object();
          for (const auto& [step, s] : r->timings) ft[step] = s;
          row["fabricate_steps"] = ft;
          row["fabricate_pieces"] = r->pieces.size();
          row["fabricate_height_mm"] = fo.height_mm;
        } else {
          row["fabricate_error"] = r.error().what();
        }
        std::printf("  fabricate %.2f s%s\n", row["fabricate_s"].get<double>(),
                    r ? "" : (" failed: " + r.error().what()).c_str());
      }
      std::fflush(stdout);
    }
    out["sizes"].push_back(row);
    if (!json_path.empty()) std::ofstream(json_path) << out.dump(1) << '\n';  // partial results survive a kill
  }
  if (!json_path.empty()) {
    std::ofstream f(json_path);
    f << out.dump(1) << '\n';
    if (!f) return std::fprintf(stderr, "bench_scaling: cannot write %s\n", json_path.c_str()), 1;
    std::printf("JSON: %s\n", json_path.c_str());
  }
  return 0;
}
