// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/animate/clip_surface_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <unordered_set>

#include "chimera/core/skinning.hpp"
#include "chimera/core/topology.hpp"
#include "chimera/core/point_segment_distance.hpp"

namespace chimera {

namespace {


// A joint's bone: segments from its bind position to each child's (a leaf: the point itself).
struct Bone {
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> segments;  // bind space
};

std::vector<Bone> bind_bones(const Skeleton& s) {
  std::vector<Eigen::Vector3d> p(s.size());
  for (int j = 0; j < s.size(); ++j) p[j] = s.joints[j].inverse_bind.inverse().block<3, 1>(0, 3);
  std::vector<Bone> bones(s.size());
  for (int j = 0; j < s.size(); ++j)
    if (s.joints[j].parent >= 0) bones[s.joints[j].parent].segments.emplace_back(p[s.joints[j].parent], p[j]);
  for (int j = 0; j < s.size(); ++j)
    if (bones[j].segments.empty()) bones[j].segments.emplace_back(p[j], p[j]);
  return bones;
}

// Distance of p to the bones of the influences, each carried by its skinning matrix.
double chain_distance(const Eigen::Vector3d& p, const std::vector<Influence>& inf, const std::vector<Bone>& bones,
                      const std::vector<Eigen::Matrix4d>& S) {
  double d = 1e300;
  for (const Influence& i : inf) {
    const Eigen::Matrix4d& M = S[i.joint];
    for (const auto& [a, b] : bones[i.joint].segments) {
      const Eigen::Vector3d A = M.topLeftCorner<3, 3>() * a + M.block<3, 1>(0, 3);
      const Eigen::Vector3d B = M.topLeftCorner<3, 3>() * b + M.block<3, 1>(0, 3);
      d = std::min(d, point_segment_distance(p, A, B));
    }
  }
  return d;
}

}  // namespace

SurfaceCheck clip_surface_check(const RiggedModel& m, const Clip& clip, const SurfaceCheckOptions& o) {
  SurfaceCheck out;
  out.clip = clip.name;
  out.duration = clip.duration();
  const Mesh& mesh = m.mesh;
  if (!m.rigged() || mesh.num_faces() == 0 || m.weights.rows() != mesh.num_vertices()) return out;
  const Skeleton& s = m.skeleton;
  const SkinWeights W = o.max_influences > 0 && max_influences(m.weights) > o.max_influences
                            ? make_weights(mesh.num_vertices(), s.size(), top_influences(m.weights, o.max_influences))
                            : m.weights;

  // Edges once, with their rest lengths.
  const double extent = (mesh.V.colwise().maxCoeff() - mesh.V.colwise().minCoeff()).maxCoeff();
  std::vector<std::pair<int, int>> edges;
  std::vector<double> rest_len;
  {
    std::unordered_set<std::uint64_t> seen;
    for (int f = 0; f < mesh.num_faces(); ++f)
      for (int k = 0; k < 3; ++k) {
        const int a = mesh.F(f, k), b = mesh.F(f, (k + 1) % 3);
        if (!seen.insert(edge_key(a, b)).second) continue;
        const double l = (mesh.V.row(a) - mesh.V.row(b)).norm();
        if (l <= o.min_edge * extent) continue;
        edges.emplace_back(a, b);
        rest_len.push_back(l);
      }
  }
  // Influences (the four largest, at least 1% each but always the largest) and rest distances.
  std::vector<std::vector<Influence>> inf = top_influences(W, 4);
  for (auto& l : inf)
    if (l.size() > 1) l.erase(std::remove_if(l.begin() + 1, l.end(), [](const Influence& i) { return i.weight < 0.01; }), l.end());
  const std::vector<Bone> bones = bind_bones(s);
  const std::vector<Eigen::Matrix4d> identity(s.size(), Eigen::Matrix4d::Identity());
  std::vector<double> rest_dist(mesh.num_vertices(), 0.0);
  for (int v = 0; v < mesh.num_vertices(); ++v)
    if (!inf[v].empty()) rest_dist[v] = chain_distance(mesh.V.row(v).transpose(), inf[v], bones, identity);

  const double D = out.duration;
  int n = D > 0 ? static_cast<int>(std::ceil(D * o.samples_per_second)) + 1 : 1;
  if (D > 0) n = std::clamp(n, std::max(o.min_samples, 2), std::max(o.max_samples, std::max(o.min_samples, 2)));
  out.samples = n;
  int worst_edge = -1, worst_vertex = -1;
  for (int i = 0; i < n; ++i) {
    const double t = n == 1 ? 0.0 : D * i / (n - 1);
    const std::vector<Eigen::Matrix4d> S = skinning_matrices(s, sample_clip(s, clip, t));
    const MatrixX3d P = linear_blend_skinning(mesh.V, W, S);
    for (size_t e = 0; e < edges.size(); ++e) {
      const double r = (P.row(edges[e].first) - P.row(edges[e].second)).norm() / rest_len[e];
      if (r > out.max_stretch) out.max_stretch = r, out.stretch_time = t, worst_edge = static_cast<int>(e);
    }
    for (int v = 0; v < mesh.num_vertices(); ++v) {
      if (inf[v].empty()) continue;
      const double d = chain_distance(P.row(v).transpose(), inf[v], bones, S) - rest_dist[v];
      if (d > out.bone_distance) out.bone_distance = d, out.bone_distance_time = t, worst_vertex = v;
    }
  }
  if (worst_edge >= 0) {
    // The joint weighting the edge most (summed over its two vertices).
    std::map<int, double> w;
    for (int v : {edges[worst_edge].first, edges[worst_edge].second})
      for (SkinWeights::InnerIterator it(W, v); it; ++it) w[static_cast<int>(it.col())] += it.value();
    auto best = std::max_element(w.begin(), w.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
    if (best != w.end()) out.stretch_joint = s.joints[best->first].name;
  }
  if (worst_vertex >= 0) out.bone_distance_joint = s.joints[inf[worst_vertex].front().joint].name;
  out.bone_distance_height = extent > 0 ? out.bone_distance / extent : 0.0;
  return out;
}

Error surface_check_error(const SurfaceCheck& c, const SurfaceCheckOptions& o) {
  char buf[512];
  std::snprintf(buf, sizeof buf, "clip '%s' stretches an edge %.1fx its rest length at t = %.2f s (joint %s), over the limit %.1fx",
                c.clip.c_str(), c.max_stretch, c.stretch_time, c.stretch_joint.empty() ? "-" : c.stretch_joint.c_str(),
                o.max_stretch);
  return bad_input("", buf);
}

Result<std::vector<SurfaceCheck>> check_model_clips(const RiggedModel& m, const SurfaceCheckOptions& o) {
  std::vector<SurfaceCheck> out;
  std::vector<std::pair<const Clip*, std::string>> all;  // source clips named SOURCE:CLIP, as in the glb
  for (const Clip& c : m.clips) all.emplace_back(&c, c.name);
  for (const SourceClip& c : m.source_clips) all.emplace_back(&c.clip, c.source + ":" + c.clip.name);
  for (const auto& [c, name] : all) {
    out.push_back(clip_surface_check(m, *c, o));
    out.back().clip = name;
    if (!out.back().passed(o)) return surface_check_error(out.back(), o);
  }
  return out;
}

}  // namespace chimera
