// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The cotangent Laplacian and the lumped mass matrix of a triangle mesh (Pinkall-Polthier, Meyer et al.).
#include <Eigen/Core>
#include <Eigen/Sparse>
#include <vector>

#include "chimera/core/mesh.hpp"

namespace chimera {

// Faces whose double area is below this fraction of their squared longest edge are skipped: their
// cotangents (up to 1e6 here) would only add round-off, and dropping a whole face keeps L negative
// semi-definite, as every face contributes the Dirichlet energy of its linear interpolant.
inline constexpr double kDegenerateFaceRatio = 1e-6;

// #V by #V symmetric L with L_ij = (cot a_ij + cot b_ij) / 2 on edges and L_ii = -sum_j L_ij, so L is
// negative semi-definite and L * 1 = 0. Only the faces listed in `faces` contribute (all faces when
// empty), so the rows of a vertex are exact whenever every face around it is listed.
Eigen::SparseMatrix<double> cotangent_laplacian(const MatrixX3d& V, const MatrixX3i& F,
                                                const std::vector<int>& faces = {});

enum class MassType {
  Barycentric,   // a third of each incident face's area
  MixedVoronoi,  // Voronoi areas, barycentric-like split for obtuse faces (Meyer et al. 2003)
};

// #V diagonal of the lumped mass matrix M; sums to the surface area of the listed faces.
Eigen::VectorXd mass_diagonal(const MatrixX3d& V, const MatrixX3i& F, MassType type = MassType::MixedVoronoi,
                              const std::vector<int>& faces = {});

}  // namespace chimera
