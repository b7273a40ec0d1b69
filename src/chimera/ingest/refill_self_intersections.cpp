// SPDX-License-Identifier: GPL-3.0-or-later
// Local repair of self-intersections by cutting out and refilling the regions around them.
//
// Why not CGAL's remove_self_intersections: on man.off it mends the small folds but gives up on
// a hand sunk into a thigh (the faces there form rings around the fingers, no topological disc,
// and it refuses those when keeping the genus), after 10 s; and its patches are coarse.
// Autorefinement unites the hand with the thigh, a handle. Here every cluster grows its own
// region until that region is a union of discs whose refill touches nothing.
#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <numeric>
#include <unordered_map>
#include <unordered_set>

#include "chimera/core/self_intersection.hpp"
#include "chimera/core/topology.hpp"
#include "chimera/core/union_find.hpp"
#include "chimera/ingest/make_watertight.hpp"

namespace chimera {

namespace {

// The surface being edited: faces are killed and added, vertices only added.
struct Surface {
  std::vector<Eigen::Vector3d> V;
  std::vector<std::array<int, 3>> F;
  std::vector<char> alive;
  std::vector<std::vector<int>> vf;  // vertex -> alive faces

  Surface(const MatrixX3d& V0, const MatrixX3i& F0) {
    V.resize(V0.rows());
    for (int i = 0; i < V0.rows(); ++i) V[i] = V0.row(i).transpose();
    vf.resize(V.size());
    for (int f = 0; f < F0.rows(); ++f) add_face(F0(f, 0), F0(f, 1), F0(f, 2));
  }
  int add_vertex(const Eigen::Vector3d& p) {
    V.push_back(p);
    vf.emplace_back();
    return static_cast<int>(V.size()) - 1;
  }
  void add_face(int a, int b, int c) {
    const int f = static_cast<int>(F.size());
    F.push_back({a, b, c});
    alive.push_back(1);
    for (int v : {a, b, c}) vf[v].push_back(f);
  }
  void kill(int f) {
    alive[f] = 0;
    for (int v : F[f]) {
      auto& l = vf[v];
      l.erase(std::find(l.begin(), l.end(), f));
    }
  }
  // The alive face other than f on the edge (a, b), or -1.
  int across(int f, int a, int b) const {
    for (int g : vf[a])
      if (g != f && (F[g][0] == b || F[g][1] == b || F[g][2] == b)) return g;
    return -1;
  }
  // Alive faces compacted, with the map back.
  MatrixX3i alive_faces(std::vector<int>& index) const {
    index.clear();
    for (size_t f = 0; f < F.size(); ++f)
      if (alive[f]) index.push_back(static_cast<int>(f));
    MatrixX3i out(index.size(), 3);
    for (size_t i = 0; i < index.size(); ++i) out.row(i) << F[index[i]][0], F[index[i]][1], F[index[i]][2];
    return out;
  }
  MatrixX3d vertices() const {
    MatrixX3d out(V.size(), 3);
    for (size_t i = 0; i < V.size(); ++i) out.row(i) = V[i].transpose();
    return out;
  }
};

// Intersecting pairs of alive faces (indices into s.F).
std::vector<std::pair<int, int>> find_pairs(const Surface& s) {
  std::vector<int> index;
  const MatrixX3i F = s.alive_faces(index);
  auto pairs = self_intersecting_faces(s.vertices(), F);
  for (auto& [a, b] : pairs) {
    a = index[a];
    b = index[b];
  }
  return pairs;
}

// Faces of each cluster: intersecting pairs and shared vertices connect them.
std::vector<std::vector<int>> clusters_of(const Surface& s, const std::vector<std::pair<int, int>>& pairs) {
  std::unordered_map<int, int> id;  // face -> dense index
  std::vector<int> faces;
  auto dense = [&](int f) {
    auto [it, inserted] = id.emplace(f, static_cast<int>(faces.size()));
    if (inserted) faces.push_back(f);
    return it->second;
  };
  for (const auto& [a, b] : pairs) dense(a), dense(b);
  UnionFind uf(static_cast<int>(faces.size()));
  for (const auto& [a, b] : pairs) uf.unite(id[a], id[b]);
  std::unordered_map<int, int> first_at_vertex;
  for (size_t i = 0; i < faces.size(); ++i)
    for (int v : s.F[faces[i]]) {
      auto [it, inserted] = first_at_vertex.emplace(v, static_cast<int>(i));
      if (!inserted) uf.unite(static_cast<int>(i), it->second);
    }
  std::unordered_map<int, int> root_to_cluster;
  std::vector<std::vector<int>> out;
  for (size_t i = 0; i < faces.size(); ++i) {
    auto [it, inserted] = root_to_cluster.emplace(uf.find(static_cast<int>(i)), static_cast<int>(out.size()));
    if (inserted) out.emplace_back();
    out[it->second].push_back(faces[i]);
  }
  return out;
}

// Vertex-connected pieces among the listed faces.
int pieces(const Surface& s, const std::vector<int>& faces) {
  UnionFind uf(static_cast<int>(faces.size()));
  std::unordered_map<int, int> first;
  for (size_t i = 0; i < faces.size(); ++i)
    for (int v : s.F[faces[i]]) {
      auto [it, inserted] = first.emplace(v, static_cast<int>(i));
      if (!inserted) uf.unite(static_cast<int>(i), it->second);
    }
  int n = 0;
  for (size_t i = 0; i < faces.size(); ++i) n += uf.find(static_cast<int>(i)) == static_cast<int>(i);
  return n;
}

// The region to cut out: a face list plus membership flags.
struct Region {
  std::vector<int> faces;
  std::vector<char> in;  // by face index
  void add(int f) {
    if (in[f]) return;
    in[f] = 1;
    faces.push_back(f);
  }
};

void grow_ring(const Surface& s, Region& r) {
  const std::vector<int> front = r.faces;
  for (int f : front)
    for (int v : s.F[f])
      for (int g : s.vf[v]) r.add(g);
}

// Adds to r the pieces of the rest of the surface that it encloses (each at most `limit` faces),
// so that cutting r out leaves one piece. False when more than one piece is larger.
bool absorb_enclosed(const Surface& s, Region& r, int limit) {
  std::vector<char> seen(s.F.size(), 0);
  int large = 0;
  std::vector<int> piece, stack;
  const std::vector<int> region = r.faces;
  for (int f0 : region)
    for (int k = 0; k < 3; ++k) {
      const int start = s.across(f0, s.F[f0][k], s.F[f0][(k + 1) % 3]);
      if (start < 0 || r.in[start] || seen[start]) continue;
      // Flood the piece, but stop counting once it is large: it is then the rest of the body.
      piece.clear();
      stack.assign(1, start);
      seen[start] = 1;
      bool big = false;
      while (!stack.empty()) {
        const int f = stack.back();
        stack.pop_back();
        piece.push_back(f);
        if (static_cast<int>(piece.size()) > limit) {
          big = true;
          break;
        }
        for (int j = 0; j < 3; ++j) {
          const int g = s.across(f, s.F[f][j], s.F[f][(j + 1) % 3]);
          if (g >= 0 && !r.in[g] && !seen[g]) {
            seen[g] = 1;
            stack.push_back(g);
          }
        }
      }
      if (big) {
        // Mark the rest of this piece as seen so that other border edges on it do not flood it
        // again: a full flood, but at most once per large piece.
        while (!stack.empty()) {
          const int f = stack.back();
          stack.pop_back();
          for (int j = 0; j < 3; ++j) {
            const int g = s.across(f, s.F[f][j], s.F[f][(j + 1) % 3]);
            if (g >= 0 && !r.in[g] && !seen[g]) {
              seen[g] = 1;
              stack.push_back(g);
            }
          }
        }
        if (++large > 1) return false;
        continue;
      }
      for (int f : piece) r.add(f);
    }
  return large == 1;
}

// True when every vertex-connected piece of r is a topological disc with a simple border, so
// that replacing each with a disc keeps the surface's topology. Collects the border vertices.
bool is_union_of_discs(const Surface& s, const Region& r, std::vector<int>& border_vertices, int& discs) {
  std::unordered_map<std::uint64_t, int> edge_faces;  // undirected edge -> faces of r on it
  for (int f : r.faces)
    for (int k = 0; k < 3; ++k) {
      const int a = s.F[f][k], b = s.F[f][(k + 1) % 3];
      ++edge_faces[half_edge_key(std::min(a, b), std::max(a, b))];
    }
  std::unordered_map<int, int> vertex_id, border_degree;
  for (int f : r.faces)
    for (int v : s.F[f]) vertex_id.emplace(v, static_cast<int>(vertex_id.size()));
  UnionFind uf(static_cast<int>(vertex_id.size()));
  for (int f : r.faces) {
    uf.unite(vertex_id[s.F[f][0]], vertex_id[s.F[f][1]]);
    uf.unite(vertex_id[s.F[f][0]], vertex_id[s.F[f][2]]);
  }
  // Per piece: chi = V - E + F, and its border loops (border vertices are simple, so loops are
  // the connected parts of the border graph).
  std::unordered_map<int, long> chi;
  for (const auto& [v, i] : vertex_id) chi[uf.find(i)] += 1;
  for (int f : r.faces) chi[uf.find(vertex_id[s.F[f][0]])] += 1;
  UnionFind loops(static_cast<int>(vertex_id.size()));
  for (const auto& [key, n] : edge_faces) {
    const int a = static_cast<int>(key >> 32), b = static_cast<int>(key & 0xffffffffu);
    chi[uf.find(vertex_id[a])] -= 1;
    if (n == 1) {
      ++border_degree[a];
      ++border_degree[b];
      loops.unite(vertex_id[a], vertex_id[b]);
    }
  }
  border_vertices.clear();
  std::unordered_map<int, int> loops_of_piece;
  for (const auto& [v, d] : border_degree) {
    if (d != 2) return false;
    border_vertices.push_back(v);
    const int i = vertex_id[v];
    if (loops.find(i) == i) ++loops_of_piece[uf.find(i)];
  }
  discs = 0;
  for (const auto& [piece, c] : chi) {
    if (c != 1) return false;
    auto it = loops_of_piece.find(piece);
    if (it == loops_of_piece.end() || it->second != 1) return false;
    ++discs;
  }
  return true;
}

struct Patch {
  std::vector<Eigen::Vector3d> new_vertices;  // get indices s.V.size() + i
  std::vector<std::array<int, 3>> faces;      // in s's vertex indices (after adding new_vertices)
};

// Fills the holes that cutting r out would leave; the surface around them (two rings) lets the
// patches be faired to it. False when the hole filler fails or leaves a non-manifold edge.
bool refill(const Surface& s, const Region& r, const std::vector<int>& border, int discs, bool fair, Patch& out) {
  std::vector<char> around(s.F.size(), 0);
  std::vector<int> ring;
  for (int v : border)
    for (int g : s.vf[v])
      if (!r.in[g] && !around[g]) around[g] = 1, ring.push_back(g);
  const size_t first_ring = ring.size();
  for (size_t i = 0; i < first_ring; ++i)
    for (int v : s.F[ring[i]])
      for (int g : s.vf[v])
        if (!r.in[g] && !around[g]) around[g] = 1, ring.push_back(g);
  std::unordered_map<int, int> local;
  std::vector<int> global;
  auto id = [&](int v) {
    auto [it, inserted] = local.emplace(v, static_cast<int>(global.size()));
    if (inserted) global.push_back(v);
    return it->second;
  };
  MatrixX3i LF(ring.size(), 3);
  for (size_t i = 0; i < ring.size(); ++i)
    for (int k = 0; k < 3; ++k) LF(i, k) = id(s.F[ring[i]][k]);
  MatrixX3d LV(global.size(), 3);
  std::vector<char> flag(global.size(), 0);
  for (size_t i = 0; i < global.size(); ++i) LV.row(i) = s.V[global[i]].transpose();
  for (int v : border) flag[local.at(v)] = 1;
  MatrixX3d NV;
  MatrixX3i PF;
  if (fill_flagged_holes(LV, LF, flag, fair, NV, PF) != discs) return false;
  const int n_local = static_cast<int>(global.size()), n_global = static_cast<int>(s.V.size());
  out.new_vertices.resize(NV.rows());
  for (int i = 0; i < NV.rows(); ++i) out.new_vertices[i] = NV.row(i).transpose();
  out.faces.resize(PF.rows());
  for (int f = 0; f < PF.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int v = PF(f, k);
      out.faces[f][k] = v < n_local ? global[v] : n_global + (v - n_local);
    }
  // Every directed edge of the patch must meet its opposite exactly once, in the patch or in the
  // ring around it: a triangulation reusing an existing edge would make it non-manifold.
  std::unordered_map<std::uint64_t, int> directed;
  for (int f : ring)
    for (int k = 0; k < 3; ++k) ++directed[half_edge_key(s.F[f][k], s.F[f][(k + 1) % 3])];
  for (const auto& t : out.faces) {
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) return false;
    for (int k = 0; k < 3; ++k) ++directed[half_edge_key(t[k], t[(k + 1) % 3])];
  }
  for (const auto& t : out.faces)
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      if (directed[half_edge_key(a, b)] != 1 || directed[half_edge_key(b, a)] != 1) return false;
    }
  return true;
}

// True when the patch intersects neither itself nor what is left of the surface.
bool patch_is_free(const Surface& s, const Region& r, const Patch& p) {
  auto point = [&](int v) -> Eigen::Vector3d {
    const int n = static_cast<int>(s.V.size());
    return v < n ? s.V[v] : p.new_vertices[v - n];
  };
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const auto& t : p.faces)
    for (int v : t) {
      lo = lo.cwiseMin(point(v));
      hi = hi.cwiseMax(point(v));
    }
  const double eps = 1e-9 * (hi - lo).norm();
  lo.array() -= eps;
  hi.array() += eps;
  std::vector<std::array<int, 3>> soup(p.faces.begin(), p.faces.end());
  for (size_t f = 0; f < s.F.size(); ++f) {
    if (!s.alive[f] || r.in[f]) continue;
    Eigen::Vector3d a = s.V[s.F[f][0]], b = a;
    for (int v : s.F[f]) {
      a = a.cwiseMin(s.V[v]);
      b = b.cwiseMax(s.V[v]);
    }
    if ((a.array() <= hi.array()).all() && (b.array() >= lo.array()).all()) soup.push_back(s.F[f]);
  }
  std::unordered_map<int, int> local;
  std::vector<int> global;
  MatrixX3i F(soup.size(), 3);
  for (size_t f = 0; f < soup.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      auto [it, inserted] = local.emplace(soup[f][k], static_cast<int>(global.size()));
      if (inserted) global.push_back(soup[f][k]);
      F(f, k) = it->second;
    }
  MatrixX3d V(global.size(), 3);
  for (size_t i = 0; i < global.size(); ++i) V.row(i) = point(global[i]).transpose();
  const int patch_faces = static_cast<int>(p.faces.size());
  for (const auto& [a, b] : self_intersecting_faces(V, F))
    if (a < patch_faces || b < patch_faces) return false;
  return true;
}

void apply(Surface& s, const Region& r, const Patch& p) {
  for (int f : r.faces) s.kill(f);
  for (const auto& q : p.new_vertices) s.add_vertex(q);
  for (const auto& t : p.faces) s.add_face(t[0], t[1], t[2]);
}

}  // namespace

bool refill_self_intersections(MatrixX3d& V, MatrixX3i& F, const RefillOptions& opts, RefillReport* report,
                               const std::vector<std::pair<int, int>>* known_pairs) {
  RefillReport rep;
  Surface s(V, F);
  const int n_input = static_cast<int>(V.rows());
  const int enclosed_limit = std::max(1, static_cast<int>(opts.max_enclosed_fraction * F.rows()));
  std::vector<std::pair<int, int>> pairs = known_pairs ? *known_pairs : find_pairs(s);
  bool mended_all = true;
  for (int round = 0; round < opts.max_rounds && !pairs.empty(); ++round) {
    auto clusters = clusters_of(s, pairs);
    std::vector<int> cluster_pairs(clusters.size(), 0);
    {
      std::unordered_map<int, int> cluster_of_face;
      for (size_t c = 0; c < clusters.size(); ++c)
        for (int f : clusters[c]) cluster_of_face[f] = static_cast<int>(c);
      for (const auto& pr : pairs) ++cluster_pairs[cluster_of_face[pr.first]];
    }
    std::vector<size_t> order(clusters.size());
    std::iota(order.begin(), order.end(), 0);
    // Largest first: its region is the likeliest to swallow smaller clusters nearby.
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return cluster_pairs[a] > cluster_pairs[b]; });
    mended_all = true;
    for (size_t c : order) {
      RefilledCluster info;
      info.pairs = cluster_pairs[c];
      info.faces = static_cast<int>(clusters[c].size());
      info.sides = pieces(s, clusters[c]);
      info.round = round;
      Eigen::Vector3d centre = Eigen::Vector3d::Zero(), lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
      for (int f : clusters[c]) {
        const Eigen::Vector3d m = (s.V[s.F[f][0]] + s.V[s.F[f][1]] + s.V[s.F[f][2]]) / 3.0;
        centre += m;
        lo = lo.cwiseMin(m);
        hi = hi.cwiseMax(m);
      }
      centre /= std::max<size_t>(1, clusters[c].size());
      for (int k = 0; k < 3; ++k) info.centre[k] = centre[k];
      info.extent = (hi - lo).norm();
      // An earlier region may have cut this cluster out already.
      Region r;
      r.in.assign(s.F.size(), 0);
      for (int f : clusters[c])
        if (s.alive[f]) r.add(f);
      if (r.faces.empty()) {
        info.rings = -1;
        rep.clusters.push_back(info);
        continue;
      }
      bool done = false;
      for (int rings = 1; rings <= opts.max_rings && !done; ++rings) {
        grow_ring(s, r);
        Region cut = r;
        if (!absorb_enclosed(s, cut, enclosed_limit)) continue;
        const int enclosed = static_cast<int>(cut.faces.size() - r.faces.size());
        std::vector<int> border;
        int discs = 0;
        if (!is_union_of_discs(s, cut, border, discs)) continue;
        Patch p;
        if (!refill(s, cut, border, discs, opts.fair, p)) continue;
        if (!patch_is_free(s, cut, p)) continue;
        info.rings = rings;
        info.faces_removed = static_cast<int>(cut.faces.size());
        info.faces_added = static_cast<int>(p.faces.size());
        info.faces_enclosed = enclosed;
        rep.faces_removed += info.faces_removed;
        rep.faces_added += info.faces_added;
        apply(s, cut, p);
        done = true;
      }
      if (!done) mended_all = false;
      rep.clusters.push_back(info);
    }
    // Every face of every pair is cut out by now, and each patch was tested against everything
    // alive when it went in (later ones against it): no pair is left, and testing the whole
    // surface again (a fifth of the time here) is left to the caller's final check.
    if (mended_all) {
      pairs.clear();
      break;
    }
    pairs = find_pairs(s);
  }
  rep.pairs_left = static_cast<int>(pairs.size());
  if (!pairs.empty()) {
    if (report) *report = std::move(rep);
    return false;
  }
  // Compact: surviving input vertices first, in their order, then the patches'.
  std::vector<int> index;
  MatrixX3i F2 = s.alive_faces(index);
  std::vector<int> remap(s.V.size(), -1);
  for (int f = 0; f < F2.rows(); ++f)
    for (int k = 0; k < 3; ++k) remap[F2(f, k)] = 0;
  int n = 0;
  for (size_t v = 0; v < s.V.size(); ++v)
    if (remap[v] == 0) {
      remap[v] = n++;
      if (static_cast<int>(v) < n_input) ++rep.vertices_kept;
    }
  MatrixX3d V2(n, 3);
  for (size_t v = 0; v < s.V.size(); ++v)
    if (remap[v] >= 0) V2.row(remap[v]) = s.V[v].transpose();
  for (int f = 0; f < F2.rows(); ++f)
    for (int k = 0; k < 3; ++k) F2(f, k) = remap[F2(f, k)];
  V = std::move(V2);
  F = std::move(F2);
  if (report) *report = std::move(rep);
  return true;
}

}  // namespace chimera
