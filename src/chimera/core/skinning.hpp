// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Posing: linear blend skinning of a rigged model.
#include <Eigen/Core>
#include <vector>

#include "chimera/core/mesh.hpp"
#include "chimera/core/skin.hpp"
#include "chimera/core/transform.hpp"

namespace chimera {

struct Skeleton;
struct RiggedModel;

// Skinning matrices G_j * IB_j for #J joints in the given local pose.
std::vector<Eigen::Matrix4d> skinning_matrices(const Skeleton& s, const std::vector<Trs>& local);

// Linear blend skinning: v' = sum_j w_ij (G_j IB_j) v. V is #V by 3, W is #V by #J.
MatrixX3d linear_blend_skinning(const MatrixX3d& V, const SkinWeights& W,
                                const std::vector<Eigen::Matrix4d>& skinning);

// The model's vertices in the given local pose.
MatrixX3d pose_vertices(const RiggedModel& m, const std::vector<Trs>& local);

}  // namespace chimera
