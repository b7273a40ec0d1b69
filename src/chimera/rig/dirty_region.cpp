// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/rig/dirty_region.hpp"

#include <algorithm>
#include <optional>

#include "chimera/core/vertex_adjacency.hpp"

namespace chimera {

std::vector<char> dirty_vertices(const NearestVisibleBones& nearest, const std::vector<BoneSegment>& bones,
                                 const SkinWeights& W) {
  std::vector<char> dirty(nearest.size(), 1);
  for (int e = 0; e < nearest.size(); ++e) {
    const int v = nearest.vertices[e];
    double sum = 0;
    int count = 0;
    for (SkinWeights::InnerIterator it(W, v); it; ++it)
      if (it.value() > 0) sum += it.value(), ++count;
    if (count == 0) continue;
    // "Above average": the closest bone's weight is at least the mean positive weight (a single
    // weight equals its own average, and is clean). The tolerance absorbs round-off in equal shares.
    const double mean = sum / count;
    for (int k = nearest.offsets[e]; k < nearest.offsets[e + 1]; ++k)
      if (W.coeff(v, bones[nearest.bones[k]].joint) >= mean * (1.0 - 1e-9)) {
        dirty[e] = 0;
        break;
      }
  }
  return dirty;
}

Result<DirtyRegion> dirty_region(const MatrixX3d& V, const MatrixX3i& F, const Skeleton& s, const SkinWeights& W,
                                 const std::vector<int>& seeds, const BoneHeatOptions& heat,
                                 const DirtyRegionOptions& opts, const RayOccluder* shared_occ) {
  const int nv = static_cast<int>(V.rows());
  if (const std::string e = bone_heat_input_problem(V, F, s); !e.empty()) return bad_input("", "dirty region: " + e);
  if (W.rows() != nv || W.cols() != s.size())
    return bad_input("", "dirty region: the weights are " + std::to_string(W.rows()) + " by " +
                             std::to_string(W.cols()) + ", not #V by #J");
  for (int v : seeds)
    if (v < 0 || v >= nv) return bad_input("", "dirty region: seed vertex " + std::to_string(v) + " is out of range");

  auto guarded = guard("", [&]() -> Result<DirtyRegion> {
    std::optional<RayOccluder> own_occ;
    if (!shared_occ) {
      auto built = RayOccluder::build(V, F);
      if (!built) return built.error();
      own_occ.emplace(std::move(built.value()));
    }
    const RayOccluder& occ = shared_occ ? *shared_occ : *own_occ;
    const std::vector<BoneSegment> bones = heat_bone_segments(s, occ, heat);
    const VertexAdjacency adj = vertex_adjacency(F, nv);

    DirtyRegion out;
    std::vector<char> joint_dirty(s.size(), 0), seen(nv, 0);
    std::vector<int> frontier;
    for (int v : seeds)
      if (!seen[v]) seen[v] = 1, frontier.push_back(v);
    // Breadth first, one ring at a time so that each ring's rays run in parallel.
    while (!frontier.empty()) {
      const NearestVisibleBones nb = nearest_visible_bones(occ, V, bones, frontier, heat.visibility);
      const std::vector<char> dirty = dirty_vertices(nb, bones, W);
      std::vector<int> next;
      for (int e = 0; e < nb.size(); ++e) {
        if (!dirty[e]) continue;
        const int v = nb.vertices[e];
        out.dirty.push_back(v);
        for (int k = nb.offsets[e]; k < nb.offsets[e + 1]; ++k) joint_dirty[bones[nb.bones[k]].joint] = 1;
        if (opts.include_weighted_joints)
          for (SkinWeights::InnerIterator it(W, v); it; ++it)
            if (it.value() > 0) joint_dirty[it.col()] = 1;
        for (int u : adj.neighbours(v))
          if (!seen[u]) seen[u] = 1, next.push_back(u);
      }
      frontier.swap(next);
    }
    std::sort(out.dirty.begin(), out.dirty.end());
    out.region = k_ring(adj, out.dirty, std::max(opts.expand_rings, 0));
    if (opts.include_weighted_joints && !out.region.empty()) {
      // The ring just outside the region is its Dirichlet boundary: whatever is weighted there must
      // be solved for inside, or its weight would stop at the region's edge.
      std::vector<char> in(nv, 0);
      for (int v : out.region) in[v] = 1;
      for (int v : out.region)
        for (int u : adj.neighbours(v))
          if (!in[u])
            for (SkinWeights::InnerIterator it(W, u); it; ++it)
              if (it.value() > 0) joint_dirty[it.col()] = 1;
    }
    for (int j = 0; j < s.size(); ++j)
      if (joint_dirty[j]) out.joints.push_back(j);
    return out;
  });
  if (!guarded.ok()) return guarded.error();
  return std::move(guarded.value());
}

}  // namespace chimera
