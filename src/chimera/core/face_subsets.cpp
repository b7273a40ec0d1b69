// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/core/face_subsets.hpp"

#include "chimera/core/topology.hpp"

namespace chimera {

MatrixX3i select_faces(const MatrixX3i& F, const std::vector<int>& faces) {
  MatrixX3i out(faces.size(), 3);
  for (size_t i = 0; i < faces.size(); ++i) out.row(i) = F.row(faces[i]);
  return out;
}

FaceSubset compact_faces(const MatrixX3d& V, const MatrixX3i& F, const std::vector<int>& faces) {
  std::vector<int> remap(V.rows(), -1), order;
  FaceSubset s;
  s.F.resize(faces.size(), 3);
  for (size_t i = 0; i < faces.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      int& r = remap[F(faces[i], k)];
      if (r < 0) r = static_cast<int>(order.size()), order.push_back(F(faces[i], k));
      s.F(i, k) = r;
    }
  s.V.resize(order.size(), 3);
  for (size_t i = 0; i < order.size(); ++i) s.V.row(i) = V.row(order[i]);
  return s;
}

std::vector<std::vector<int>> component_faces(const MatrixX3i& F, int num_vertices) {
  Eigen::VectorXi comp;
  const int n = F.rows() ? connected_components(F, num_vertices, comp) : 0;
  std::vector<std::vector<int>> out(n);
  for (int f = 0; f < F.rows(); ++f) out[comp[f]].push_back(f);
  return out;
}

}  // namespace chimera
