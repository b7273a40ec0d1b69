// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/rig/dirty_region.hpp"

#include <algorithm>
#include <optional>

namespace chimera {

namespace {

// Vertex adjacency in compressed rows: the neighbours of v are nbr[off[v] .. off[v+1]).
struct Adjacency {
  std::vector<int> off, nbr;
};

Adjacency vertex_adjacency(const MatrixX3i& F, int nv) {
  Adjacency a;
  a.off.assign(nv + 1, 0);
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) a.off[F(f, k) + 1] += 2;
  for (int v = 0; v < nv; ++v) a.off[v + 1] += a.off[v];
  a.nbr.resize(a.off[nv]);
  std::vector<int> fill(a.off.begin(), a.off.end() - 1);
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int v = F(f, k);
      a.nbr[fill[v]++] = F(f, (k + 1) % 3);
      a.nbr[fill[v]++] = F(f, (k + 2) % 3);
    }
  // Each edge was seen from both faces: deduplicate per vertex.
  std::vector<int> out_off(nv + 1, 0), out;
  out.reserve(a.nbr.size() / 2);
  for (int v = 0; v < nv; ++v) {
    auto b = a.nbr.begin() + a.off[v], e = a.nbr.begin() + a.off[v + 1];
    std::sort(b, e);
    e = std::unique(b, e);
    out.insert(out.end(), b, e);
    out_off[v + 1] = static_cast<int>(out.size());
  }
  return {std::move(out_off), std::move(out)};
}

std::vector<int> grow(const Adjacency& adj, int nv, const std::vector<int>& start, int rings) {
  std::vector<char> in(nv, 0);
  std::vector<int> frontier, all;
  for (int v : start)
    if (v >= 0 && v < nv && !in[v]) in[v] = 1, frontier.push_back(v), all.push_back(v);
  for (int r = 0; r < rings && !frontier.empty(); ++r) {
    std::vector<int> next;
    for (int v : frontier)
      for (int k = adj.off[v]; k < adj.off[v + 1]; ++k)
        if (!in[adj.nbr[k]]) in[adj.nbr[k]] = 1, next.push_back(adj.nbr[k]), all.push_back(adj.nbr[k]);
    frontier.swap(next);
  }
  std::sort(all.begin(), all.end());
  return all;
}

}  // namespace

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

std::vector<int> expand_rings(const MatrixX3i& F, int num_vertices, const std::vector<int>& start, int rings) {
  return grow(vertex_adjacency(F, num_vertices), num_vertices, start, rings);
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
    const Adjacency adj = vertex_adjacency(F, nv);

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
        for (int k = adj.off[v]; k < adj.off[v + 1]; ++k)
          if (!seen[adj.nbr[k]]) seen[adj.nbr[k]] = 1, next.push_back(adj.nbr[k]);
      }
      frontier.swap(next);
    }
    std::sort(out.dirty.begin(), out.dirty.end());
    out.region = grow(adj, nv, out.dirty, std::max(opts.expand_rings, 0));
    if (opts.include_weighted_joints && !out.region.empty()) {
      // The ring just outside the region is its Dirichlet boundary: whatever is weighted there must
      // be solved for inside, or its weight would stop at the region's edge.
      std::vector<char> in(nv, 0);
      for (int v : out.region) in[v] = 1;
      for (int v : out.region)
        for (int k = adj.off[v]; k < adj.off[v + 1]; ++k)
          if (!in[adj.nbr[k]])
            for (SkinWeights::InnerIterator it(W, adj.nbr[k]); it; ++it)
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
