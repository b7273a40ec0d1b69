// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/rig/cotangent_laplacian.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace chimera {

namespace {

// Calls f(face) for the listed faces, or for every face when the list is empty.
template <class Fn>
void for_faces(const MatrixX3i& F, const std::vector<int>& faces, Fn&& f) {
  if (faces.empty()) {
    for (int i = 0; i < F.rows(); ++i) f(i);
  } else {
    for (int i : faces) f(i);
  }
}

struct Corner {
  Eigen::Vector3d e[3];  // e[k] is the edge opposite corner k, from corner k+1 to corner k+2
  double cot[3];         // cotangent of the angle at corner k
  double double_area;
  bool degenerate;
};

Corner face_geometry(const MatrixX3d& V, const MatrixX3i& F, int f) {
  Corner c{};
  for (int k = 0; k < 3; ++k)
    c.e[k] = V.row(F(f, (k + 2) % 3)) - V.row(F(f, (k + 1) % 3));
  c.double_area = c.e[0].cross(c.e[1]).norm();
  const double longest = std::max({c.e[0].squaredNorm(), c.e[1].squaredNorm(), c.e[2].squaredNorm()});
  c.degenerate = !(c.double_area > kDegenerateFaceRatio * longest);
  for (int k = 0; k < 3; ++k) {
    // The angle at corner k lies between the edges to corners k+1 and k+2: e[k+2] and -e[k+1].
    const Eigen::Vector3d& a = c.e[(k + 2) % 3];
    const Eigen::Vector3d& b = c.e[(k + 1) % 3];
    c.cot[k] = c.degenerate ? 0.0 : -a.dot(b) / c.double_area;
  }
  return c;
}

}  // namespace

Eigen::SparseMatrix<double> cotangent_laplacian(const MatrixX3d& V, const MatrixX3i& F,
                                                const std::vector<int>& faces) {
  // Assembled straight into compressed columns: triplets would cost four times the memory, and on
  // a 20k-face mesh the page faults of that scratch space took as long as the factorization.
  const int n = static_cast<int>(V.rows());
  std::vector<int> start(n + 1, 0);
  for_faces(F, faces, [&](int f) {
    for (int k = 0; k < 3; ++k) start[F(f, k) + 1] += 2;
  });
  for (int v = 0; v < n; ++v) start[v + 1] += start[v] + 1;  // + 1: the diagonal
  std::vector<std::pair<int, double>> entries(start[n]);
  std::vector<int> fill(start.begin(), start.end() - 1);
  Eigen::VectorXd diag = Eigen::VectorXd::Zero(n);
  for_faces(F, faces, [&](int f) {
    const Corner c = face_geometry(V, F, f);
    if (c.degenerate) return;
    for (int k = 0; k < 3; ++k) {
      const int i = F(f, (k + 1) % 3), j = F(f, (k + 2) % 3);
      const double w = 0.5 * c.cot[k];
      entries[fill[i]++] = {j, w};
      entries[fill[j]++] = {i, w};
      diag(i) -= w;
      diag(j) -= w;
    }
  });
  Eigen::SparseMatrix<double> L(n, n);
  std::vector<int> outer(n + 1, 0);
  std::vector<int> inner;
  std::vector<double> value;
  inner.reserve(start[n]);
  value.reserve(start[n]);
  for (int v = 0; v < n; ++v) {
    auto b = entries.begin() + start[v], e = entries.begin() + fill[v];
    *e++ = {v, diag(v)};
    std::sort(b, e, [](const auto& x, const auto& y) { return x.first < y.first; });
    for (auto it = b; it != e; ++it) {
      if (!inner.empty() && static_cast<int>(inner.size()) > outer[v] && inner.back() == it->first) {
        value.back() += it->second;  // the second face of an interior edge
      } else {
        inner.push_back(it->first);
        value.push_back(it->second);
      }
    }
    outer[v + 1] = static_cast<int>(inner.size());
  }
  L.resizeNonZeros(static_cast<Eigen::Index>(inner.size()));
  std::copy(outer.begin(), outer.end(), L.outerIndexPtr());
  std::copy(inner.begin(), inner.end(), L.innerIndexPtr());
  std::copy(value.begin(), value.end(), L.valuePtr());
  return L;
}

Eigen::VectorXd mass_diagonal(const MatrixX3d& V, const MatrixX3i& F, MassType type, const std::vector<int>& faces) {
  Eigen::VectorXd m = Eigen::VectorXd::Zero(V.rows());
  for_faces(F, faces, [&](int f) {
    const Corner c = face_geometry(V, F, f);
    const double area = 0.5 * c.double_area;
    if (type == MassType::Barycentric || c.degenerate) {
      for (int k = 0; k < 3; ++k) m(F(f, k)) += area / 3.0;
      return;
    }
    int obtuse = -1;
    for (int k = 0; k < 3; ++k)
      if (c.cot[k] < 0) obtuse = k;
    for (int k = 0; k < 3; ++k) {
      double a;
      if (obtuse < 0) {
        // Voronoi area of corner k: (|e_{k+1}|^2 cot_{k+1} + |e_{k+2}|^2 cot_{k+2}) / 8.
        a = (c.e[(k + 1) % 3].squaredNorm() * c.cot[(k + 1) % 3] +
             c.e[(k + 2) % 3].squaredNorm() * c.cot[(k + 2) % 3]) / 8.0;
      } else {
        a = (k == obtuse) ? area / 2.0 : area / 4.0;
      }
      m(F(f, k)) += a;
    }
  });
  return m;
}

}  // namespace chimera
