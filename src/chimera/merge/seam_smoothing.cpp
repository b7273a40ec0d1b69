// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/merge/seam_smoothing.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <iterator>
#include <queue>
#include <tuple>
#include <unordered_map>

#include "chimera/core/growable_mesh.hpp"
#include "chimera/core/vertex_adjacency.hpp"
#include "chimera/merge/remesh_seam_faces.hpp"

namespace chimera {

namespace {

using Vec3 = Eigen::Vector3d;
using Tri = std::array<int, 3>;
}  // namespace

SeamRefinement refine_seam(Mesh& mesh, std::vector<int>& seam_faces, const SeamSmoothingOptions& opts) {
  SeamRefinement out;
  std::sort(seam_faces.begin(), seam_faces.end());
  seam_faces.erase(std::unique(seam_faces.begin(), seam_faces.end()), seam_faces.end());
  seam_faces.erase(std::remove_if(seam_faces.begin(), seam_faces.end(),
                                  [&](int f) { return f < 0 || f >= mesh.num_faces(); }),
                   seam_faces.end());
  if (seam_faces.empty() || !validate_mesh(mesh).empty()) return out;

  // The remesher reads only the faces around the seam's vertices and changes only the seam, so it
  // runs on that neighbourhood alone (a few thousand faces of a 40k-face merge), and the result
  // is spliced back. Vertices, faces and table entries keep their relative order in the
  // neighbourhood, so every sorted or tie-broken choice of the remesher is the same as on the
  // whole mesh.
  const int nv = mesh.num_vertices(), nf = mesh.num_faces();
  const bool uv = mesh.has_uv(), nrm = mesh.has_normals(), col = mesh.C.rows() > 0, mat = mesh.FM.size() > 0;
  std::vector<char> seam_v(nv, 0), is_seam(nf, 0);
  for (int f : seam_faces) {
    is_seam[f] = 1;
    for (int k = 0; k < 3; ++k) seam_v[mesh.F(f, k)] = 1;
  }
  std::vector<int> local;  // full face of each neighbourhood face, ascending
  for (int f = 0; f < nf; ++f)
    if (seam_v[mesh.F(f, 0)] || seam_v[mesh.F(f, 1)] || seam_v[mesh.F(f, 2)]) local.push_back(f);
  auto compact = [](const MatrixX3i& T, const std::vector<int>& faces, int n, std::vector<int>& to_full) {
    std::vector<int> to_sub(n, -1);
    for (int f : faces)
      for (int k = 0; k < 3; ++k) to_sub[T(f, k)] = 0;
    to_full.clear();
    for (int i = 0; i < n; ++i)
      if (to_sub[i] == 0) {
        to_sub[i] = static_cast<int>(to_full.size());
        to_full.push_back(i);
      }
    MatrixX3i S(faces.size(), 3);
    for (size_t i = 0; i < faces.size(); ++i)
      for (int k = 0; k < 3; ++k) S(i, k) = to_sub[T(faces[i], k)];
    return S;
  };
  Mesh sub;
  std::vector<int> v_full, tc_full, n_full;
  sub.F = compact(mesh.F, local, nv, v_full);
  sub.V.resize(v_full.size(), 3);
  for (size_t i = 0; i < v_full.size(); ++i) sub.V.row(i) = mesh.V.row(v_full[i]);
  if (col) {
    sub.C.resize(v_full.size(), 4);
    for (size_t i = 0; i < v_full.size(); ++i) sub.C.row(i) = mesh.C.row(v_full[i]);
  }
  if (uv) {
    sub.FTC = compact(mesh.FTC, local, static_cast<int>(mesh.TC.rows()), tc_full);
    sub.TC.resize(tc_full.size(), 2);
    for (size_t i = 0; i < tc_full.size(); ++i) sub.TC.row(i) = mesh.TC.row(tc_full[i]);
  }
  if (nrm) {
    sub.FN = compact(mesh.FN, local, static_cast<int>(mesh.N.rows()), n_full);
    sub.N.resize(n_full.size(), 3);
    for (size_t i = 0; i < n_full.size(); ++i) sub.N.row(i) = mesh.N.row(n_full[i]);
  }
  if (mat) {
    sub.FM.resize(local.size());
    for (size_t i = 0; i < local.size(); ++i) sub.FM[i] = mesh.FM[local[i]];
  }
  std::vector<int> sub_seam;
  for (size_t i = 0; i < local.size(); ++i)
    if (is_seam[local[i]]) sub_seam.push_back(static_cast<int>(i));

  GrowableMesh w(sub);
  const std::vector<int> origin = remesh_seam_faces(w, sub_seam, opts, out);

  // Splice back. Created vertices and table entries go after the mesh's own.
  const int nsv = static_cast<int>(v_full.size());
  const int created = static_cast<int>(w.V.size()) - nsv;
  auto vertex = [&](int v) { return v < nsv ? v_full[v] : nv + (v - nsv); };
  auto grow_rows = [](auto& M, Eigen::Index rows) {
    using Mat = std::decay_t<decltype(M)>;
    Mat G(rows, M.cols());
    G.topRows(M.rows()) = M;
    M = std::move(G);
  };
  grow_rows(mesh.V, nv + created);
  for (int i = 0; i < created; ++i) mesh.V.row(nv + i) = w.V[nsv + i].transpose();
  if (col) {
    grow_rows(mesh.C, nv + created);
    for (int i = 0; i < created; ++i) mesh.C.row(nv + i) = w.C[nsv + i].transpose();
  }
  const int ntc = static_cast<int>(mesh.TC.rows()), nn = static_cast<int>(mesh.N.rows());
  const int stc = static_cast<int>(tc_full.size()), sn = static_cast<int>(n_full.size());
  if (uv) {
    grow_rows(mesh.TC, ntc + static_cast<Eigen::Index>(w.TC.size()) - stc);
    for (int i = stc; i < static_cast<int>(w.TC.size()); ++i) mesh.TC.row(ntc + i - stc) = w.TC[i].transpose();
  }
  if (nrm) {
    grow_rows(mesh.N, nn + static_cast<Eigen::Index>(w.N.size()) - sn);
    for (int i = sn; i < static_cast<int>(w.N.size()); ++i) mesh.N.row(nn + i - sn) = w.N[i].transpose();
  }
  // Kept faces: the neighbourhood's survivors (in order, at their full positions) then the new ones.
  std::vector<int> kept_at(local.size(), -1);  // neighbourhood face -> kept index
  std::vector<int> fresh;                       // kept indices of created faces
  for (size_t i = 0; i < origin.size(); ++i) {
    if (origin[i] < static_cast<int>(local.size())) kept_at[origin[i]] = static_cast<int>(i);
    else fresh.push_back(static_cast<int>(i));
  }
  std::vector<char> sub_is_seam(origin.size(), 0);
  for (int f : sub_seam) sub_is_seam[f] = 1;
  std::vector<int> order;  // per output face: -1 - (full face) when unchanged, else kept index
  order.reserve(nf + fresh.size());
  for (int f = 0, li = 0; f < nf; ++f) {
    const bool in_local = li < static_cast<int>(local.size()) && local[li] == f;
    if (!in_local) {
      order.push_back(-1 - f);
    } else {
      if (kept_at[li] >= 0) order.push_back(kept_at[li]);
      ++li;
    }
  }
  order.insert(order.end(), fresh.begin(), fresh.end());
  const Eigen::Index out_nf = static_cast<Eigen::Index>(order.size());
  MatrixX3i F(out_nf, 3), FTC, FN;
  Eigen::VectorXi FM;
  if (uv) FTC.resize(out_nf, 3);
  if (nrm) FN.resize(out_nf, 3);
  if (mat) FM.resize(out_nf);
  seam_faces.clear();
  for (Eigen::Index o = 0; o < out_nf; ++o) {
    const int src = order[o];
    if (src < 0) {
      const int f = -1 - src;
      F.row(o) = mesh.F.row(f);
      if (uv) FTC.row(o) = mesh.FTC.row(f);
      if (nrm) FN.row(o) = mesh.FN.row(f);
      if (mat) FM[o] = mesh.FM[f];
      continue;
    }
    if (sub_is_seam[src]) seam_faces.push_back(static_cast<int>(o));
    for (int k = 0; k < 3; ++k) {
      F(o, k) = vertex(w.F[src][k]);
      if (uv) FTC(o, k) = w.FTC[src][k] < stc ? tc_full[w.FTC[src][k]] : ntc + w.FTC[src][k] - stc;
      if (nrm) FN(o, k) = w.FN[src][k] < sn ? n_full[w.FN[src][k]] : nn + w.FN[src][k] - sn;
    }
    if (mat) FM[o] = w.FM[src];
  }
  mesh.F = std::move(F);
  if (uv) mesh.FTC = std::move(FTC);
  if (nrm) mesh.FN = std::move(FN);
  if (mat) mesh.FM = std::move(FM);
  for (int& v : out.new_vertices) v = vertex(v);
  for (auto& a : out.anchors) a = {vertex(a[0]), vertex(a[1])};
  return out;
}

std::vector<int> smooth_seam(MatrixX3d& V, const MatrixX3i& F, const std::vector<int>& seam_faces,
                             const SeamSmoothingOptions& opts) {
  const int nv = static_cast<int>(V.rows());
  if (F.size() && (F.minCoeff() < 0 || F.maxCoeff() >= nv)) return {};
  std::vector<int> seam_vertices;
  for (int f : seam_faces)
    for (int k = 0; f >= 0 && f < F.rows() && k < 3; ++k) seam_vertices.push_back(F(f, k));
  const VertexAdjacency adj = vertex_adjacency(F, nv);
  const std::vector<int> region = k_ring(adj, seam_vertices, opts.rings);
  // The umbrella operator: the mean of each vertex's distinct neighbours.
  std::vector<std::span<const int>> nbrs(region.size());
  for (size_t r = 0; r < region.size(); ++r) nbrs[r] = adj.neighbours(region[r]);
  std::vector<Vec3> delta(region.size());
  for (int it = 0; it < opts.iterations; ++it)
    for (double step : {opts.lambda, opts.mu}) {
      for (size_t r = 0; r < region.size(); ++r) {
        Vec3 mean = Vec3::Zero();
        for (int u : nbrs[r]) mean += V.row(u).transpose();
        delta[r] = nbrs[r].empty() ? Vec3::Zero() : Vec3(mean / double(nbrs[r].size()) - V.row(region[r]).transpose());
      }
      for (size_t r = 0; r < region.size(); ++r) V.row(region[r]) += step * delta[r].transpose();
    }
  return region;
}

}  // namespace chimera
