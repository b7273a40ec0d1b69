// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/core/growable_mesh.hpp"

namespace chimera {

GrowableMesh::GrowableMesh(const Mesh& m) {
  V.resize(m.V.rows());
  for (int i = 0; i < m.V.rows(); ++i) V[i] = m.V.row(i).transpose();
  auto tris = [](const MatrixX3i& M) {
    std::vector<Tri> out(M.rows());
    for (int f = 0; f < M.rows(); ++f) out[f] = {M(f, 0), M(f, 1), M(f, 2)};
    return out;
  };
  F = tris(m.F);
  FTC = tris(m.FTC);
  FN = tris(m.FN);
  TC.resize(m.TC.rows());
  for (int i = 0; i < m.TC.rows(); ++i) TC[i] = m.TC.row(i).transpose();
  N.resize(m.N.rows());
  for (int i = 0; i < m.N.rows(); ++i) N[i] = m.N.row(i).transpose();
  C.resize(m.C.rows());
  for (int i = 0; i < m.C.rows(); ++i) C[i] = m.C.row(i).transpose();
  FM.assign(m.FM.data(), m.FM.data() + m.FM.size());
}

void GrowableMesh::store(Mesh& m) const {
  m.V.resize(V.size(), 3);
  for (size_t i = 0; i < V.size(); ++i) m.V.row(i) = V[i].transpose();
  auto back = [](const std::vector<Tri>& T, MatrixX3i& M) {
    M.resize(T.size(), 3);
    for (size_t f = 0; f < T.size(); ++f) M.row(f) << T[f][0], T[f][1], T[f][2];
  };
  back(F, m.F);
  if (!FTC.empty()) back(FTC, m.FTC);
  if (!FN.empty()) back(FN, m.FN);
  m.TC.resize(TC.size(), 2);
  for (size_t i = 0; i < TC.size(); ++i) m.TC.row(i) = TC[i].transpose();
  m.N.resize(N.size(), 3);
  for (size_t i = 0; i < N.size(); ++i) m.N.row(i) = N[i].transpose();
  m.C.resize(C.size(), 4);
  for (size_t i = 0; i < C.size(); ++i) m.C.row(i) = C[i].transpose();
  m.FM = Eigen::Map<const Eigen::VectorXi>(FM.data(), static_cast<Eigen::Index>(FM.size()));
}

}  // namespace chimera
