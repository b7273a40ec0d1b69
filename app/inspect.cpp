// SPDX-License-Identifier: GPL-3.0-or-later
#include <nlohmann/json.hpp>
#include <cstdio>
#include <iostream>

#include "chimera/core/geometry.hpp"
#include "chimera/core/self_intersection.hpp"
#include "chimera/core/topology.hpp"
#include "chimera/io/load.hpp"
#include "cli.hpp"

namespace chimera::app {

int run_inspect(const InspectArgs& a) {
  io::LoadOptions opts;
  for (const auto& f : a.anims) opts.extra_clips.emplace_back(f);
  auto loaded = io::load_model_with_warnings(a.file, opts);
  if (!loaded) return report(loaded.error());
  const RiggedModel& m = loaded->model;
  const Mesh& mesh = m.mesh;

  const TopologyReport topo = analyze_topology(mesh.F, mesh.num_vertices());
  const auto hits = mesh.num_faces() ? self_intersecting_faces(mesh.V, mesh.F, 1000) : std::vector<std::pair<int, int>>{};
  const Box box = bounding_box(mesh.V);
  const UpAxisGuess up = guess_up_axis(mesh.V, mesh.F);

  nlohmann::json j;
  j["file"] = a.file;
  j["vertices"] = topo.vertices;
  j["triangles"] = topo.faces;
  j["components"] = topo.components;
  j["closed"] = topo.closed();
  j["manifold"] = topo.manifold();
  j["oriented"] = topo.oriented();
  j["boundary_edges"] = topo.boundary_edges;
  j["nonmanifold_edges"] = topo.nonmanifold_edges;
  j["nonmanifold_vertices"] = topo.nonmanifold_vertices;
  j["self_intersecting"] = !hits.empty();
  j["self_intersection_pairs"] = hits.size();
  j["self_intersection_pairs_capped"] = hits.size() >= 1000;
  j["genus"] = topo.genus >= 0 ? nlohmann::json(topo.genus) : nlohmann::json(nullptr);
  if (topo.faces) {
    const double vol = signed_volume(mesh.V, mesh.F);
    j["volume"] = topo.closed() ? nlohmann::json(vol) : nlohmann::json(nullptr);
    j["area"] = surface_area(mesh.V, mesh.F);
  }
  j["bbox"] = {{"min", {box.min.x(), box.min.y(), box.min.z()}}, {"max", {box.max.x(), box.max.y(), box.max.z()}}};
  j["up_axis"] = {{"axis", up.name()}, {"confidence", up.confidence}};
  j["joints"] = m.skeleton.size();
  j["max_influences"] = m.rigged() ? max_influences(m.weights) : 0;
  j["uv"] = mesh.has_uv();
  j["materials"] = m.materials.size();
  j["images"] = m.images.size();
  nlohmann::json clips = nlohmann::json::array();
  for (const auto& c : m.clips) clips.push_back({{"name", c.name}, {"duration", c.duration()}, {"keys", c.num_keys()}});
  j["clips"] = clips;
  nlohmann::json joints = nlohmann::json::array();
  for (const auto& jt : m.skeleton.joints)
    joints.push_back({{"name", jt.name},
                      {"parent", jt.parent >= 0 ? nlohmann::json(m.skeleton.joints[jt.parent].name) : nlohmann::json(nullptr)},
                      {"label", jt.label}});
  j["joint_list"] = joints;
  if (!loaded->warnings.empty()) j["warnings"] = loaded->warnings;
  warn(a.file, loaded->warnings);

  if (a.json) {
    std::cout << j.dump(2) << "\n";
    return kExitOk;
  }
  std::printf("%s\n", a.file.c_str());
  std::printf("  vertices %d, triangles %d, components %d\n", topo.vertices, topo.faces, topo.components);
  std::printf("  closed %s, 2-manifold %s, oriented %s, self-intersecting %s", topo.closed() ? "yes" : "no",
              topo.manifold() ? "yes" : "no", topo.oriented() ? "yes" : "no", hits.empty() ? "no" : "yes");
  if (topo.genus >= 0) std::printf(", genus %d", topo.genus);
  std::printf("\n");
  if (!topo.closed())
    std::printf("  boundary edges %d, non-manifold edges %d\n", topo.boundary_edges, topo.nonmanifold_edges);
  std::printf("  bbox [%.4g %.4g %.4g] .. [%.4g %.4g %.4g], up axis guess %s (confidence %.2f)\n", box.min.x(),
              box.min.y(), box.min.z(), box.max.x(), box.max.y(), box.max.z(), up.name(), up.confidence);
  std::printf("  joints %d, max influences per vertex %d\n", m.skeleton.size(),
              m.rigged() ? max_influences(m.weights) : 0);
  std::printf("  clips %zu\n", m.clips.size());
  for (const auto& c : m.clips) std::printf("    %-24s %8.3f s  %6d keys\n", c.name.c_str(), c.duration(), c.num_keys());
  return kExitOk;
}

}  // namespace chimera::app
