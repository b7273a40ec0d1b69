// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/core/topology.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <unordered_map>

#include "chimera/core/union_find.hpp"

namespace chimera {

namespace {

// Undirected edge -> the faces using it, each with the direction it traverses it (+1 for a<b).
struct EdgeUse {
  std::vector<std::pair<int, int>> faces;  // (face, direction)
};

std::unordered_map<std::uint64_t, EdgeUse> edge_map(const MatrixX3i& F) {
  std::unordered_map<std::uint64_t, EdgeUse> em;
  em.reserve(F.rows() * 2);
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      em[edge_key(a, b)].faces.emplace_back(f, a < b ? 1 : -1);
    }
  return em;
}

}  // namespace

std::vector<int> weld_vertices(Mesh& m, double tol, int* dropped_faces) {
  const int n = m.num_vertices();
  std::vector<int> old_to_new(n, -1);
  std::vector<int> representative;
  if (tol <= 0) {
    std::map<std::array<double, 3>, int> seen;
    for (int v = 0; v < n; ++v) {
      const std::array<double, 3> key{m.V(v, 0), m.V(v, 1), m.V(v, 2)};
      auto [it, inserted] = seen.emplace(key, static_cast<int>(representative.size()));
      if (inserted) representative.push_back(v);
      old_to_new[v] = it->second;
    }
  } else {
    // Grid hashing with cell size tol: a match is within the 27 neighbouring cells.
    std::unordered_map<std::uint64_t, std::vector<int>> grid;
    auto cell = [&](int v, int d) { return static_cast<std::int64_t>(std::floor(m.V(v, d) / tol)); };
    auto key = [](std::int64_t x, std::int64_t y, std::int64_t z) {
      return (static_cast<std::uint64_t>(x & 0x1fffff) << 42) | (static_cast<std::uint64_t>(y & 0x1fffff) << 21) |
             static_cast<std::uint64_t>(z & 0x1fffff);
    };
    for (int v = 0; v < n; ++v) {
      const std::int64_t cx = cell(v, 0), cy = cell(v, 1), cz = cell(v, 2);
      int found = -1;
      for (int dx = -1; dx <= 1 && found < 0; ++dx)
        for (int dy = -1; dy <= 1 && found < 0; ++dy)
          for (int dz = -1; dz <= 1 && found < 0; ++dz) {
            auto it = grid.find(key(cx + dx, cy + dy, cz + dz));
            if (it == grid.end()) continue;
            for (int r : it->second)
              if ((m.V.row(representative[r]) - m.V.row(v)).norm() <= tol) {
                found = r;
                break;
              }
          }
      if (found < 0) {
        found = static_cast<int>(representative.size());
        representative.push_back(v);
        grid[key(cx, cy, cz)].push_back(found);
      }
      old_to_new[v] = found;
    }
  }
  MatrixX3d V(representative.size(), 3);
  for (size_t i = 0; i < representative.size(); ++i) V.row(i) = m.V.row(representative[i]);
  if (m.C.rows()) {
    MatrixX4d C(representative.size(), 4);
    for (size_t i = 0; i < representative.size(); ++i) C.row(i) = m.C.row(representative[i]);
    m.C = C;
  }
  m.V = V;

  // Remap faces, dropping those that collapsed; keep the corner tables in step.
  std::vector<int> keep;
  keep.reserve(m.F.rows());
  for (int f = 0; f < m.F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) m.F(f, k) = old_to_new[m.F(f, k)];
    if (m.F(f, 0) != m.F(f, 1) && m.F(f, 1) != m.F(f, 2) && m.F(f, 0) != m.F(f, 2)) keep.push_back(f);
  }
  if (dropped_faces) *dropped_faces = static_cast<int>(m.F.rows() - keep.size());
  if (keep.size() != static_cast<size_t>(m.F.rows())) {
    auto pick = [&](auto& M) {
      if (M.rows() == 0) return;
      std::decay_t<decltype(M)> out(keep.size(), M.cols());
      for (size_t i = 0; i < keep.size(); ++i) out.row(i) = M.row(keep[i]);
      M = out;
    };
    pick(m.F);
    pick(m.FTC);
    pick(m.FN);
    if (m.FM.size()) {
      Eigen::VectorXi fm(keep.size());
      for (size_t i = 0; i < keep.size(); ++i) fm[i] = m.FM[keep[i]];
      m.FM = fm;
    }
  }
  return old_to_new;
}

int connected_components(const MatrixX3i& F, int num_vertices, Eigen::VectorXi& face_component) {
  // Faces sharing a vertex are connected: a vertex-level union is what "one piece" means to a
  // printer and to the welding step (two shells touching at a vertex are still one solid there).
  UnionFind uf(num_vertices);
  for (int f = 0; f < F.rows(); ++f) {
    uf.unite(F(f, 0), F(f, 1));
    uf.unite(F(f, 1), F(f, 2));
  }
  std::unordered_map<int, int> id;
  face_component.resize(F.rows());
  for (int f = 0; f < F.rows(); ++f) {
    const int r = uf.find(F(f, 0));
    auto it = id.emplace(r, static_cast<int>(id.size())).first;
    face_component[f] = it->second;
  }
  return static_cast<int>(id.size());
}

TopologyReport analyze_topology(const MatrixX3i& F, int num_vertices) {
  // Sorted half-edges rather than edge_map: this runs several times per ingest on meshes of
  // 50k faces, where a hash map of vectors dominated its cost.
  TopologyReport r;
  r.faces = static_cast<int>(F.rows());
  struct HalfEdge {
    std::uint64_t key;
    int face;
    int dir;  // +1 when the face traverses the edge from its smaller vertex
  };
  std::vector<HalfEdge> he;
  he.reserve(static_cast<size_t>(F.rows()) * 3);
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      he.push_back({edge_key(a, b), f, a < b ? 1 : -1});
    }
  std::sort(he.begin(), he.end(), [](const HalfEdge& x, const HalfEdge& y) { return x.key < y.key; });

  // Vertex fans: the corners (face, vertex) around v joined through manifold edges incident to v.
  // More than one fan means the surface pinches at v.
  UnionFind corners(static_cast<int>(F.rows()) * 3);
  auto join_corners = [&](int v, int f1, int f2) {
    for (int i = 0; i < 3; ++i)
      if (F(f1, i) == v)
        for (int j = 0; j < 3; ++j)
          if (F(f2, j) == v) corners.unite(3 * f1 + i, 3 * f2 + j);
  };
  for (size_t i = 0; i < he.size();) {
    size_t j = i;
    while (j < he.size() && he[j].key == he[i].key) ++j;
    ++r.edges;
    const size_t uses = j - i;
    if (uses == 1) ++r.boundary_edges;
    if (uses >= 3) ++r.nonmanifold_edges;
    if (uses == 2) {
      if (he[i].dir == he[i + 1].dir) ++r.inconsistent_edges;
      const int a = static_cast<int>(he[i].key >> 32), b = static_cast<int>(he[i].key & 0xffffffffu);
      join_corners(a, he[i].face, he[i + 1].face);
      if (b != a) join_corners(b, he[i].face, he[i + 1].face);
    }
    i = j;
  }
  std::vector<int> fans(num_vertices, 0), used(num_vertices, 0);
  for (int c = 0; c < 3 * static_cast<int>(F.rows()); ++c) {
    const int v = F(c / 3, c % 3);
    used[v] = 1;
    if (corners.find(c) == c) ++fans[v];
  }
  for (int v = 0; v < num_vertices; ++v) {
    if (!used[v]) {
      ++r.isolated_vertices;
      continue;
    }
    ++r.vertices;
    if (fans[v] > 1) ++r.nonmanifold_vertices;
  }

  Eigen::VectorXi comp;
  r.components = r.faces ? connected_components(F, num_vertices, comp) : 0;
  if (r.closed() && r.manifold() && r.oriented() && r.faces > 0) {
    std::vector<long> cv(r.components, 0), ce(r.components, 0), cf(r.components, 0);
    std::vector<int> vcomp(num_vertices, -1);
    for (int f = 0; f < F.rows(); ++f) {
      ++cf[comp[f]];
      for (int k = 0; k < 3; ++k) vcomp[F(f, k)] = comp[f];
    }
    for (int v = 0; v < num_vertices; ++v)
      if (vcomp[v] >= 0) ++cv[vcomp[v]];
    for (int f = 0; f < F.rows(); ++f) ce[comp[f]] += 3;  // each edge counted twice on a closed mesh
    long genus = 0;
    for (int c = 0; c < r.components; ++c) genus += (2 - (cv[c] - ce[c] / 2 + cf[c])) / 2;
    r.genus = static_cast<int>(genus);
  }
  return r;
}

std::vector<std::vector<int>> boundary_loops(const MatrixX3i& F, int num_vertices) {
  const auto em = edge_map(F);
  std::multimap<int, int> next;  // boundary half-edge a -> b, in the face's own direction
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      if (em.at(edge_key(a, b)).faces.size() == 1) next.emplace(a, b);
    }
  std::vector<std::vector<int>> loops;
  while (!next.empty()) {
    auto it = next.begin();
    const int start = it->first;
    std::vector<int> loop{start};
    int cur = it->second;
    next.erase(it);
    while (cur != start) {
      loop.push_back(cur);
      auto nx = next.find(cur);
      if (nx == next.end()) break;  // open chain at a non-manifold spot: keep what was traced
      cur = nx->second;
      next.erase(nx);
    }
    loops.push_back(std::move(loop));
  }
  return loops;
}

std::vector<int> orient_loop_like_boundary(const MatrixX3i& F, std::vector<int> loop) {
  if (loop.size() < 2) return loop;
  const int a = loop[0], b = loop[1];
  bool forward = false, backward = false;
  for (int f = 0; f < F.rows(); ++f)
    for (int c = 0; c < 3; ++c) {
      const int u = F(f, c), w = F(f, (c + 1) % 3);
      forward |= u == a && w == b;
      backward |= u == b && w == a;
    }
  if (!forward && backward) std::reverse(loop.begin(), loop.end());
  return loop;
}

}  // namespace chimera
