// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Carrying skin weights and surface attributes from a mesh onto a new surface that lies close to it
// (a repaired or remeshed version of it), by interpolation at the closest point of the source.
#include <Eigen/Core>
#include <vector>

#include "chimera/core/closest_point_index.hpp"
#include "chimera/core/mesh.hpp"
#include "chimera/core/skin.hpp"

namespace chimera {

struct TransferOptions {
  // Interpolated weights below this are dropped before normalizing, so that blending three
  // vertices' influences does not leave a tail of negligible ones.
  double prune_below = 1e-6;
};

// Skin weights of the points V_dst (#Vd by 3), each interpolated barycentrically on its closest
// triangle of the source (V_src #Vs by 3, F_src #Fs by 3, W_src #Vs by #J). Rows are non-negative
// and sum to one; a point whose closest triangle carries no weight takes the weights of the
// nearest weighted source vertex. Returns #Vd by #J.
SkinWeights transfer_weights(const MatrixX3d& V_src, const MatrixX3i& F_src, const SkinWeights& W_src,
                             const MatrixX3d& V_dst, const TransferOptions& opts = {});
SkinWeights transfer_weights(const ClosestPointIndex& index, const MatrixX3i& F_src, const SkinWeights& W_src,
                             const MatrixX3d& V_src, const MatrixX3d& V_dst, const TransferOptions& opts = {});

// Fills dst's attribute tables (TC/FTC, N/FN, C, FM) from src for dst's own V and F. Per-corner
// attributes are interpolated at each corner's closest point, unless that point lies in another
// chart (UV island or smoothing group) than the closest point of the face's centroid: then the
// corner is extrapolated in the centroid's source triangle, so that no new face straddles a seam.
// Vertex colours are interpolated at the closest point, materials taken from the centroid's face.
void transfer_surface_attributes(const Mesh& src, const ClosestPointIndex& src_index, Mesh& dst);

}  // namespace chimera
