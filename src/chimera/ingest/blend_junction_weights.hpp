// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Skin weights made continuous where a repair joined surfaces that the artist skinned apart.
//
// A character is often modelled as pieces that pass through each other (a tail pushed into the
// body, a head into the neck), each skinned to its own bones; a viewer skins them apart and the
// pieces slide. Making the surface watertight unites them (or a wrap bridges them): the new
// surface has edges whose two ends lie on different pieces, and closest-point transfer gives
// them the two pieces' weights, say the tail's and the pelvis's, across an edge a fraction of a
// millimetre long. Posed, that edge tears (Frankie's tail: 540x its rest length). Here:
//   1. junction edges: edges of the new surface whose ends carry weights more than
//      `weight_jump` apart (L1) and whose closest source points lie on source sheets that do not
//      meet near them (no path over source faces within `sheet_reach` edge lengths), or of which
//      an end lies farther than `gap` from the source (in a gap a wrap filled); a sharp
//      weight change the artist made on one sheet (a rigid box figure) is left as it is;
//   2. a band around them: vertices within `radius` (of the diagonal; at least `min_rings`
//      rings) of a junction edge's end, measured along the new surface's edges;
//   3. the band's weights replaced by the harmonic interpolation of the weights around it
//      (graph Laplacian with conductance 1/length, Dirichlet on the band's neighbours): a convex
//      combination, so rows stay non-negative and sum to 1, and the change spreads over the
//      band's width; a short edge binds its ends, so no sliver carries a jump.
// This is weight inpainting (R. Abdrashitov, K. Raichstat, J. Monsen, D. Hill, "Robust skin
// weights transfer via weight inpainting", SIGGRAPH Asia 2023 Technical Communications) with the
// junction test above as its choice of which vertices to inpaint.
#include <vector>

#include "chimera/core/closest_point_index.hpp"
#include "chimera/core/mesh.hpp"
#include "chimera/core/skin.hpp"

namespace chimera {

struct JunctionBlendOptions {
  // Rows sum to 1, so the L1 between two is at most 2 (no joint in common); a half overlap is 1.
  double weight_jump = 1.0;
  // Two closest points are on one sheet when source faces joined by vertices lead from one to the
  // other within this many times the larger of the new edge's length and their distance.
  double sheet_reach = 4.0;
  // An end farther than this (of the source's diagonal) from the source lies in a gap the repair
  // filled: its edge is a junction whatever the sheets. Three times the wrap's offset (diag/1500).
  double gap = 0.002;
  // Band half-width as a fraction of the new surface's bounding-box diagonal: measured on Frankie's
  // tail (docs/INGEST.md, "Skin weights across a repair").
  double radius = 0.03;
  int min_rings = 2;
  double prune_below = 1e-4;  // blended weights under this are dropped before renormalizing
};

struct BlendedWeights {
  SkinWeights weights;       // #V by #J, rows non-negative and summing to 1 where W's did
  int junction_edges = 0;    // edges found by step 1
  int blended_vertices = 0;  // the band (step 2): vertices whose rows were replaced
};

// The edges (pairs of vertex indices into V_dst) of the new surface that join source sheets with
// different weights (step 1). V_src/F_src: the source the weights came from (#Vs by 3, #Fs by 3),
// `index` built on them; V_dst/F_dst: the new surface; W_dst: its #Vd by #J weights.
std::vector<std::pair<int, int>> junction_edges(const ClosestPointIndex& index, const MatrixX3d& V_src,
                                                const MatrixX3i& F_src, const MatrixX3d& V_dst, const MatrixX3i& F_dst,
                                                const SkinWeights& W_dst, const JunctionBlendOptions& opts = {});

// Steps 2 and 3 around the given vertices (indices into V). A band component that touches no
// vertex outside the band keeps its weights.
BlendedWeights blend_weights_around(const MatrixX3d& V, const MatrixX3i& F, const SkinWeights& W,
                                    const std::vector<int>& seeds, const JunctionBlendOptions& opts = {});

// Steps 1 to 3.
BlendedWeights blend_junction_weights(const ClosestPointIndex& index, const MatrixX3d& V_src, const MatrixX3i& F_src,
                                      const MatrixX3d& V_dst, const MatrixX3i& F_dst, const SkinWeights& W_dst,
                                      const JunctionBlendOptions& opts = {});

}  // namespace chimera
