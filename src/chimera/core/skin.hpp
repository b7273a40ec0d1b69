// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Skin weights: sparse, non-negative, rows summing to one, any number of influences per vertex.
#include <Eigen/Sparse>
#include <string>
#include <vector>

namespace chimera {

using SkinWeights = Eigen::SparseMatrix<double, Eigen::RowMajor>;  // #V by #J

struct Influence {
  int joint;
  double weight;
};

// Builds #V by #J weights from per-vertex influence lists, summing duplicates and dropping zeros.
SkinWeights make_weights(int num_vertices, int num_joints,
                         const std::vector<std::vector<Influence>>& per_vertex);
// Clamps negatives to 0 and scales each row to sum 1. Rows with no weight are left empty and
// their indices returned.
std::vector<int> normalize_weights(SkinWeights& w);
// Keeps the k largest weights of each row, renormalized (ties broken by lower joint index). A row
// with more than k takes its (k+1)-th weight off the k kept before renormalizing, so the cut is
// continuous in the weights: neighbouring vertices whose k-th and (k+1)-th joints swap both hold
// those two near 0 instead of one each (a row whose k kept all equal the (k+1)-th is cut plainly).
std::vector<std::vector<Influence>> top_influences(const SkinWeights& w, int k);
int max_influences(const SkinWeights& w);
// Empty string if every row is non-negative, finite and sums to 1 within tol; else the first problem.
std::string validate_weights(const SkinWeights& w, double tol = 1e-6);

}  // namespace chimera
