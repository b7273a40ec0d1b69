// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Which vertices and joints need new skinning weights after a merge (paper section 4.3): the dirty
// vertices reached by a flood from the merging boundary, grown by a few rings.
#include <vector>

#include "chimera/core/mesh.hpp"
#include "chimera/core/skeleton.hpp"
#include "chimera/core/skin.hpp"
#include "chimera/core/status.hpp"
#include "chimera/rig/bone_heat.hpp"

namespace chimera {

struct DirtyRegionOptions {
  // Rings added around the dirty vertices, so that recomputed and kept weights blend smoothly.
  int expand_rings = 2;
  // The paper marks each dirty vertex's closest visible bone dirty (false here). That alone leaves
  // wrong old weights in place, renormalized against the new ones, and a joint weighted just outside
  // the region keeps whatever it had inside. With true, the joints weighting a dirty vertex or the
  // ring just outside the region are recomputed too, under the same boundary conditions, so that
  // every weight continues across the region's edge and the update agrees with a full solve.
  bool include_weighted_joints = true;
};

struct DirtyRegion {
  std::vector<int> dirty;   // dirty vertices reached by the flood, ascending
  std::vector<int> region;  // the dirty vertices plus expand_rings rings, ascending: bone_heat_local's region
  std::vector<int> joints;  // dirty joints: owners of the dirty vertices' closest visible bones (and
                           // with include_weighted_joints, the joints weighting the dirty vertices
                           // or the ring around the region), ascending
};

// Paper 4.3: entry e of `nearest` is dirty when none of its closest visible bones carries a weight
// at least the average of the vertex's positive weights in W (#V by #J); a vertex without weights is
// dirty. Returns one flag per entry.
std::vector<char> dirty_vertices(const NearestVisibleBones& nearest, const std::vector<BoneSegment>& bones,
                                 const SkinWeights& W);

// Floods from `seeds` (the vertices around the merging boundary) through dirty vertices only, stopping
// at clean ones, then grows the dirty set by opts.expand_rings rings. Visibility is computed only for
// the vertices the flood reaches. W is the merged shape's current #V by #J weights; `occ` may be a
// prebuilt BVH of (V, F) to share with bone_heat_local.
Result<DirtyRegion> dirty_region(const MatrixX3d& V, const MatrixX3i& F, const Skeleton& s, const SkinWeights& W,
                                 const std::vector<int>& seeds, const BoneHeatOptions& heat = {},
                                 const DirtyRegionOptions& opts = {}, const RayOccluder* occ = nullptr);

}  // namespace chimera
