// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Merging two rigged models (paper section 4): surface (4.1), skeleton (4.2) and a local update of
// the skinning weights (4.3); and the inverse, cutting a part out of a model along its loops.
#include <vector>

#include "chimera/core/model.hpp"
#include "chimera/core/status.hpp"
#include "chimera/merge/skeleton_merge.hpp"
#include "chimera/merge/surface_merge.hpp"
#include "chimera/rig/bone_heat.hpp"
#include "chimera/rig/dirty_region.hpp"

namespace chimera {

struct MergeOptions {
  SurfaceMergeOptions surface;
  SkeletonMergeOptions skeleton;
  BoneHeatOptions heat;
  DirtyRegionOptions dirty;
  // Recompute the seam's vertices (and expand_rings rings around them) even where the dirty test
  // calls them clean. Ours: their weights are only blended from the two loops, and the test
  // (is the closest bone's weight above average?) accepts such a blend although the full solve
  // differs from it by up to 0.1 there.
  bool recompute_seam = true;
  // false: solve bone heat on the whole merged shape instead of the local update (the reference).
  bool local_update = true;
  // Also run the full bone heat of the merged shape and report how far the local update is from it
  // inside the region, and the speed-up. Costs a full solve; the result keeps the local weights.
  bool compare_full = false;
};

struct MergeReport {
  // Milliseconds per stage. carry: main and part weights into the merged joint and vertex space;
  // occluder: the Embree BVH of the merged mesh, shared by the dirty test and bone heat; dirty:
  // the flood of 4.3; heat: bone_heat_local (or the full solve when local_update is false).
  double surface_ms = 0, skeleton_ms = 0, carry_ms = 0, occluder_ms = 0, dirty_ms = 0, heat_ms = 0, total_ms = 0;
  int seed_vertices = 0;    // vertices of the seam faces and those smoothing moved: the flood's seeds
  int dirty_vertices = 0;
  int region_vertices = 0;  // dirty vertices plus the rings around them, solved for
  std::vector<int> dirty_joints;  // merged joint indices
  BoneHeatStats heat;
  // The local update left a row empty or unnormalized (only possible on a broken carried weight
  // set) and the full solve was used instead.
  bool fell_back_to_full = false;
  // With compare_full: the full solve's time (sharing the BVH), the largest and the mean over the
  // region's vertices of max_j |W_local - W_full|, and full_ms / (dirty_ms + heat_ms).
  bool compared = false;
  double full_ms = 0, max_difference = 0, mean_difference = 0, speedup = 0;
  // The same outside the region, where the carried weights are kept: the local update's boundary
  // condition, so the floor of what it can match inside (0 only if main and part were skinned as
  // the full solve of the merged shape would skin them).
  double outside_max_difference = 0, outside_mean_difference = 0;
  // The carried weights (before the update) against the full solve, in the region.
  double carried_max_difference = 0, carried_mean_difference = 0;
};

struct MergeResult {
  // Main's vertices and faces first, then the part's, then the seam's (see SurfaceMerge); main's
  // joints (with the inserted one), then the part's (see SkeletonMerge); main's clips; main's then
  // the part's materials and images; main's metadata, with both models' parts renumbered.
  RiggedModel model;
  SurfaceMerge surface;    // vertex maps, seam faces and quality; its mesh has moved into model
  SkeletonMerge skeleton;  // joint maps and attach site; its skeleton and clips have moved into model
  MergeReport report;
};

// Merges part into main: main_loop and part_loop are boundary loops (vertex indices) of main's and
// the part's mesh, the part already placed next to main. Both models must be rigged, with #V by #J
// weights. The result is one closed 2-manifold when main and part are closed apart from their
// loops, with non-negative weights summing to 1 on every vertex. Main's clips play unchanged on
// main's joints. The part's clips, and the source clips
// both carry, become the merged model's source_clips (see carry in merge_models.cpp); joints without
// provenance get their model's name and their own. Errors (BadInput): an unrigged model, weights of the
// wrong size, and every error of surface_merge (no boundary, loops too far apart, a part that
// intersects main) and skeleton_merge.
Result<MergeResult> merge_models(const RiggedModel& main, const std::vector<int>& main_loop, const RiggedModel& part,
                                 const std::vector<int>& part_loop, const MergeOptions& opts = {});

struct RemovedPart {
  RiggedModel rest;  // the model without the part's faces and joints
  RiggedModel part;  // the part's faces and joints alone, in place
  // The cut loops, in each model's vertex indices: rest_loops[i] and part_loops[i] are the same loop.
  std::vector<std::vector<int>> rest_loops, part_loops;
  std::vector<int> rest_to_model, part_to_model;  // vertex of rest / part -> vertex of the input
  std::vector<int> rest_joints, part_joints;      // joint of rest / part -> joint of the input
};

// p with its vertices, faces and joints renumbered through the maps (old index -> new, -1 for
// gone): joints and faces that are gone are dropped, and so is a loop with any vertex gone.
Part renumber_part(const Part& p, const std::vector<int>& vmap, const std::vector<int>& fmap,
                   const std::vector<int>& jmap);

// Cuts `p` out of m: its faces, and its joints with all their descendants. Loop vertices are
// duplicated so that each side keeps an open boundary. p.boundary_loops are used when given, else
// found as the boundary loops of the part's faces that the rest shares. Weights on joints a side
// lost go to the nearest joint it kept (the nearest surviving ancestor in rest, the part's root in
// part). The part's roots get their rest global transform as rest, and their clip keys are moved
// into model space through their old parent's rest transform (exact unless that parent is scaled
// non-uniformly). Both sides keep every material and image. rest.meta.parts drops the parts
// labelled p.label and renumbers the others; part.meta.parts holds p alone, renumbered. Errors
// (BadInput): no faces, faces out of range, all faces, joints out of range or every joint, a loop
// vertex not on the cut, no boundary shared with the rest.
Result<RemovedPart> remove_part(const RiggedModel& m, const Part& p);

}  // namespace chimera
