// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/fabricate/balance_poses.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <unordered_map>

#include "chimera/core/convex_polygon.hpp"
#include "chimera/core/geometry.hpp"
#include "chimera/core/point_index.hpp"
#include "chimera/fabricate/solid_primitives.hpp"

namespace chimera {

namespace {
Eigen::Vector3d apply(const Eigen::Matrix4d& T, const Eigen::Vector3d& p) {
  return T.topLeftCorner<3, 3>() * p + T.topRightCorner<3, 1>();
}

// The point of largest margin by a grid search refined around the best cell (the margin of a
// convex polygon is concave, so this converges to its maximum).
Eigen::Vector2d chebyshev_centre(const std::vector<Eigen::Vector2d>& poly, double& margin) {
  Eigen::Vector2d lo = poly.front(), hi = poly.front();
  for (const auto& q : poly) {
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  Eigen::Vector2d best = (lo + hi) / 2;
  margin = signed_distance_to_convex_polygon(poly, best);
  Eigen::Vector2d span = hi - lo;
  Eigen::Vector2d c = best;
  for (int level = 0; level < 6; ++level) {
    const int n = 24;
    for (int i = 0; i <= n; ++i)
      for (int j = 0; j <= n; ++j) {
        const Eigen::Vector2d q = c - span / 2 + Eigen::Vector2d(span.x() * i / n, span.y() * j / n);
        const double m = signed_distance_to_convex_polygon(poly, q);
        if (m > margin) {
          margin = m;
          best = q;
        }
      }
    c = best;
    span /= 6;
  }
  return best;
}

// A carvable piece's voxel grid (spacing h, over its bounding box, in its rest frame).
struct Grid {
  int piece = 0;
  Box box;
  Eigen::Vector3i dims = Eigen::Vector3i::Zero();
};

// A voxel that may be carved: its grid, index and centre (rest frame).
struct Cand {
  int grid;
  Eigen::Vector3i v;
  Eigen::Vector3d q;
};

// The voxels of grid gi inside the closed piece `torso` (parity of the crossings of a column
// along y, triangles binned by column) and at least `need` from its surface (measured to surface
// samples no farther apart than h / 2, so conservatively), appended to cand. Sets g's box and
// dims; true when any voxel qualified.
bool add_carvable_voxels(const Mesh& torso, double h, double need, int gi, Grid& g, std::vector<Cand>& cand) {
  g.box = bounding_box(torso.V);
  const Box& box = g.box;
  g.dims = ((box.size() / h).array().ceil().cast<int>() + 1).matrix();
  const Eigen::Vector3i dims = g.dims;
  // Column crossings along y for inside tests, triangles binned by column.
  std::vector<std::vector<int>> bins(static_cast<size_t>(dims.x()) * dims.z());
  for (int f = 0; f < torso.F.rows(); ++f) {
    Eigen::Vector3d lo = torso.V.row(torso.F(f, 0)), hi = lo;
    for (int c = 1; c < 3; ++c) {
      lo = lo.cwiseMin(torso.V.row(torso.F(f, c)).transpose());
      hi = hi.cwiseMax(torso.V.row(torso.F(f, c)).transpose());
    }
    const int i0 = std::max(0, int(std::floor((lo.x() - box.min.x()) / h - 0.5)));
    const int i1 = std::min(dims.x() - 1, int(std::ceil((hi.x() - box.min.x()) / h - 0.5)));
    const int k0 = std::max(0, int(std::floor((lo.z() - box.min.z()) / h - 0.5)));
    const int k1 = std::min(dims.z() - 1, int(std::ceil((hi.z() - box.min.z()) / h - 0.5)));
    for (int i = i0; i <= i1; ++i)
      for (int k = k0; k <= k1; ++k) bins[i * dims.z() + k].push_back(f);
  }
  // Surface samples no farther apart than h / 2, for a conservative distance to the surface.
  const double s = h / 2;
  std::vector<Eigen::Vector3d> samples;
  for (int f = 0; f < torso.F.rows(); ++f) {
    const Eigen::Vector3d a = torso.V.row(torso.F(f, 0)), b = torso.V.row(torso.F(f, 1)), c = torso.V.row(torso.F(f, 2));
    const double e = std::max({(a - b).norm(), (b - c).norm(), (c - a).norm()});
    const int n = std::max(1, int(std::ceil(e / s)));
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j) samples.push_back(a + (b - a) * (double(i) / n) + (c - a) * (double(j) / n));
  }
  MatrixX3d S(samples.size(), 3);
  for (size_t i = 0; i < samples.size(); ++i) S.row(i) = samples[i].transpose();
  const PointIndex index(S);
  bool any = false;
  for (int i = 0; i < dims.x(); ++i)
    for (int k = 0; k < dims.z(); ++k) {
      // A slightly irrational offset keeps the ray off edges and vertices.
      const double px = box.min.x() + h * (i + 0.5) + 1e-7 * h, pz = box.min.z() + h * (k + 0.5) + 1.3e-7 * h;
      std::vector<double> ys;
      for (int f : bins[i * dims.z() + k]) {
        const Eigen::Vector3d a = torso.V.row(torso.F(f, 0)), b = torso.V.row(torso.F(f, 1)), c = torso.V.row(torso.F(f, 2));
        const double d = (b.x() - a.x()) * (c.z() - a.z()) - (c.x() - a.x()) * (b.z() - a.z());
        if (std::abs(d) < 1e-300) continue;
        const double u = ((px - a.x()) * (c.z() - a.z()) - (c.x() - a.x()) * (pz - a.z())) / d;
        const double v = ((b.x() - a.x()) * (pz - a.z()) - (px - a.x()) * (b.z() - a.z())) / d;
        if (u < 0 || v < 0 || u + v > 1) continue;
        ys.push_back(a.y() + u * (b.y() - a.y()) + v * (c.y() - a.y()));
      }
      std::sort(ys.begin(), ys.end());
      for (int j = 0; j < dims.y(); ++j) {
        const Eigen::Vector3d q = box.min + h * Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5);
        const auto above = std::upper_bound(ys.begin(), ys.end(), q.y()) - ys.begin();
        if (above % 2 == 0) continue;
        if (std::sqrt(index.nearest(q).second) < need) continue;
        cand.push_back({gi, Eigen::Vector3i(i, j, k), q});
        any = true;
      }
    }
  return any;
}

// The void of grid `gr` (spacing h) as a surface: the boundary faces of its carved voxels, each
// voxel face whose neighbour is not carved, outward (from carved to kept), corners shared.
template <class IsCarved>
Mesh carved_void_surface(const Grid& grid, int gr, const std::vector<Cand>& cand, const std::vector<char>& carved,
                         double h, const IsCarved& is_carved) {
  const Eigen::Vector3i& dims = grid.dims;
  std::unordered_map<long long, int> corner;
  std::vector<Eigen::Vector3d> P;
  std::vector<Eigen::Vector3i> T;
  auto vid = [&](int i, int j, int k) {
    const long long kk = (static_cast<long long>(i) * (dims.y() + 2) + j) * (dims.z() + 2) + k;
    auto it = corner.find(kk);
    if (it != corner.end()) return it->second;
    P.push_back(grid.box.min + h * Eigen::Vector3d(i, j, k));
    return corner[kk] = static_cast<int>(P.size()) - 1;
  };
  for (int c = 0; c < static_cast<int>(cand.size()); ++c) {
    if (!carved[c] || cand[c].grid != gr) continue;
    for (int ax = 0; ax < 3; ++ax)
      for (int side = 0; side < 2; ++side) {
        Eigen::Vector3i nb = cand[c].v;
        nb[ax] += side ? 1 : -1;
        if (is_carved(gr, nb.x(), nb.y(), nb.z())) continue;
        const int b1 = (ax + 1) % 3, b2 = (ax + 2) % 3;
        int quad[4];
        const int off[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
        for (int q = 0; q < 4; ++q) {
          Eigen::Vector3i p = cand[c].v;
          p[ax] += side;
          p[b1] += off[q][0];
          p[b2] += off[q][1];
          quad[q] = vid(p.x(), p.y(), p.z());
        }
        if (side) {
          T.emplace_back(quad[0], quad[1], quad[2]);
          T.emplace_back(quad[0], quad[2], quad[3]);
        } else {
          T.emplace_back(quad[0], quad[2], quad[1]);
          T.emplace_back(quad[0], quad[3], quad[2]);
        }
      }
  }
  Mesh vm;
  vm.V.resize(P.size(), 3);
  for (size_t i = 0; i < P.size(); ++i) vm.V.row(i) = P[i].transpose();
  vm.F.resize(T.size(), 3);
  for (size_t i = 0; i < T.size(); ++i) vm.F.row(i) = T[i].transpose();
  return vm;
}

}  // namespace

Result<BalanceResult> balance_poses(const std::vector<Mesh>& pieces, const std::vector<PiecePose>& poses,
                                    const BalanceOptions& o) {
  if (pieces.empty()) return bad_input("", "no pieces to balance");
  if (poses.empty()) return bad_input("", "no poses to balance");
  BalanceResult res;
  const int K = static_cast<int>(poses.size());
  std::vector<MassProperties> mp;
  for (const auto& p : pieces) mp.push_back(mass_properties(p.V, p.F));
  // Support polygons and ground shifts.
  res.poses.resize(K);
  for (int k = 0; k < K; ++k) {
    double ymin = std::numeric_limits<double>::infinity();
    for (size_t p = 0; p < pieces.size(); ++p)
      for (int i = 0; i < pieces[p].V.rows(); ++i) ymin = std::min(ymin, apply(poses[k][p], pieces[p].V.row(i).transpose()).y());
    std::vector<Eigen::Vector2d> contact;
    for (size_t p = 0; p < pieces.size(); ++p)
      for (int i = 0; i < pieces[p].V.rows(); ++i) {
        const Eigen::Vector3d q = apply(poses[k][p], pieces[p].V.row(i).transpose());
        if (q.y() - ymin <= o.contact_tolerance) contact.emplace_back(q.x(), q.z());
      }
    auto& pb = res.poses[k];
    pb.ground_shift = -ymin;
    pb.support = convex_hull_2d(contact);
    if (pb.support.size() >= 3)
      pb.target = chebyshev_centre(pb.support, pb.target_margin);
    else {
      pb.target = pb.support.empty() ? Eigen::Vector2d::Zero() : pb.support.front();
      pb.target_margin = 0;
    }
  }
  // Carvable pieces: the torso, and (ours, beyond the paper) every piece holding at least
  // carve_min_fraction of the volume: a heavy head or neck overhanging the support moves the
  // centre of mass most per unit carved. Each piece's grid is in its own rest frame and moves
  // rigidly with it, so it is consistent across the poses as the torso's is.
  double total = 0;
  for (size_t p = 0; p < pieces.size(); ++p) total += mp[p].volume;
  const Box torso_box = bounding_box(pieces[0].V);
  const double h = o.voxel > 0 ? o.voxel : torso_box.size().maxCoeff() / 96;
  res.voxel = h;
  res.grid_origin = torso_box.min;
  const double hv = h * h * h;
  std::vector<Grid> grids;
  std::vector<Cand> cand;
  const double need = o.min_wall + h * std::sqrt(3.0) / 2 + h / 2;
  for (size_t p = 0; p < pieces.size(); ++p) {
    if (p > 0 && !(o.carve_min_fraction >= 0 && mp[p].volume >= o.carve_min_fraction * total)) continue;
    Grid g;
    g.piece = static_cast<int>(p);
    if (add_carvable_voxels(pieces[p], h, need, static_cast<int>(grids.size()), g, cand)) grids.push_back(g);
  }
  res.candidates = static_cast<int>(cand.size());
  // Carving state.
  const int N = static_cast<int>(cand.size());
  const int G = static_cast<int>(grids.size());
  std::vector<char> carved(N, 0), locked(N, 0);
  std::unordered_map<long long, int> id;
  auto key = [&](int g, int i, int j, int k) {
    const Eigen::Vector3i& d = grids[g].dims;
    return (static_cast<long long>(g) << 40) + ((static_cast<long long>(i + 1) * (d.y() + 2) + (j + 1)) * (d.z() + 2) + (k + 1));
  };
  for (int c = 0; c < N; ++c) id[key(cand[c].grid, cand[c].v.x(), cand[c].v.y(), cand[c].v.z())] = c;
  std::vector<Eigen::Vector3d> first(K, Eigen::Vector3d::Zero());
  for (int k = 0; k < K; ++k)
    for (size_t p = 0; p < pieces.size(); ++p) first[k] += mp[p].volume * apply(poses[k][p], mp[p].centroid);
  int n_carved = 0;
  std::vector<int> n_g(G, 0);
  std::vector<Eigen::Vector3d> sum_g(G, Eigen::Vector3d::Zero());
  auto com = [&](int k) -> Eigen::Vector3d {
    Eigen::Vector3d f = first[k];
    for (int g = 0; g < G; ++g) {
      if (!n_g[g]) continue;
      const Eigen::Matrix4d& T = poses[k][grids[g].piece];
      f -= hv * (T.topLeftCorner<3, 3>() * sum_g[g] + n_g[g] * T.topRightCorner<3, 1>());
    }
    return f / (total - n_carved * hv);
  };
  auto margin = [&](int k) {
    const Eigen::Vector3d c = com(k);
    return signed_distance_to_convex_polygon(res.poses[k].support, Eigen::Vector2d(c.x(), c.z()));
  };
  for (int k = 0; k < K; ++k) {
    res.poses[k].com_before = com(k);
    res.poses[k].margin_before = margin(k);
  }
  auto set = [&](int c, bool on) {
    if (carved[c] == on) return;
    carved[c] = on;
    n_carved += on ? 1 : -1;
    n_g[cand[c].grid] += on ? 1 : -1;
    sum_g[cand[c].grid] += on ? cand[c].q : -cand[c].q;
  };
  auto is_carved = [&](int g, int i, int j, int k) {
    auto it = id.find(key(g, i, j, k));
    return it != id.end() && carved[it->second];
  };
  auto worst = [&]() {
    double w = std::numeric_limits<double>::infinity();
    for (int k = 0; k < K; ++k) w = std::min(w, margin(k));
    return w;
  };
  auto all_ok = [&]() { return worst() >= o.min_margin; };
  // The carving with the best worst margin seen is the one kept: carving for one pose can tip
  // another, and the heuristic may overshoot before it runs out of candidates.
  std::vector<char> best_carved = carved;
  double best_worst = worst();
  auto remember = [&]() {
    const double w = worst();
    if (w > best_worst + 1e-12) {
      best_worst = w;
      best_carved = carved;
    }
  };
  // A pose with a degenerate support (fewer than three contacts) cannot stand, whatever is carved.
  for (int round = 0; round < 8 && !all_ok(); ++round) {
    bool progress = false;
    while (!all_ok()) {
      // A pose that stands already is its own target (c*_k = c0_k): its plane would only shrink
      // the candidates of the poses that need carving. Once carving tips it below min_margin it
      // gets its plane back.
      std::vector<Eigen::Vector2d> g(K, Eigen::Vector2d::Zero());
      for (int k = 0; k < K; ++k) {
        const Eigen::Vector3d c = com(k);
        if (margin(k) < o.min_margin) g[k] = Eigen::Vector2d(c.x(), c.z()) - res.poses[k].target;  // (c0_k - c*_k)^perp-g
      }
      std::vector<std::pair<double, int>> order;
      for (int c = 0; c < N; ++c) {
        if (carved[c] || locked[c]) continue;
        bool in_all = true;
        double di = 0;
        for (int k = 0; k < K && in_all; ++k) {
          const Eigen::Vector3d qk = apply(poses[k][grids[cand[c].grid].piece], cand[c].q);
          const double t = (Eigen::Vector2d(qk.x(), qk.z()) - res.poses[k].target).dot(g[k]);
          if (g[k].squaredNorm() > 1e-18 && t <= 0) in_all = false;
          di += t;  // paper §5.2 Eq. 6: d_i = sum_k (v_i - c*_k) . (c0_k - c*_k)^perp-g
        }
        if (in_all) order.emplace_back(di, c);
      }
      if (order.empty()) break;
      std::sort(order.begin(), order.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
      const size_t batch = std::max<size_t>(1, static_cast<size_t>(o.batch_fraction * order.size()));
      for (size_t i = 0; i < batch && i < order.size(); ++i) set(order[i].second, true);
      progress = true;
      remember();
    }
    if (!all_ok())  // out of candidates: back to the best state seen
      for (int c = 0; c < N; ++c) set(c, best_carved[c] != 0);
    // Well-composed: no two carved voxels meeting only along an edge or at a corner (and no two
    // kept ones so), or the voxel boundary would not be a 2-manifold. Un-carve and lock to fix.
    bool changed = true;
    while (changed) {
      changed = false;
      for (int c = 0; c < N; ++c) {
        if (!carved[c]) continue;
        const int gr = cand[c].grid;
        const Eigen::Vector3i v = cand[c].v;
        for (int dx = -1; dx <= 0 && carved[c]; ++dx)
          for (int dy = -1; dy <= 0 && carved[c]; ++dy)
            for (int dz = -1; dz <= 0 && carved[c]; ++dz) {
              bool b[2][2][2];
              int count = 0;
              for (int a = 0; a < 2; ++a)
                for (int e = 0; e < 2; ++e)
                  for (int f = 0; f < 2; ++f) count += b[a][e][f] = is_carved(gr, v.x() + dx + a, v.y() + dy + e, v.z() + dz + f);
              bool bad = false;
              // C1 on the six faces of the block.
              for (int ax = 0; ax < 3 && !bad; ++ax)
                for (int side = 0; side < 2 && !bad; ++side) {
                  bool q[2][2];
                  for (int s1 = 0; s1 < 2; ++s1)
                    for (int s2 = 0; s2 < 2; ++s2) {
                      int idx[3];
                      idx[ax] = side;
                      idx[(ax + 1) % 3] = s1;
                      idx[(ax + 2) % 3] = s2;
                      q[s1][s2] = b[idx[0]][idx[1]][idx[2]];
                    }
                  if (q[0][0] == q[1][1] && q[0][1] == q[1][0] && q[0][0] != q[0][1]) bad = true;
                }
              // C2: an antipodal pair alone (or alone missing).
              if (!bad && (count == 2 || count == 6))
                for (int a = 0; a < 2 && !bad; ++a)
                  for (int e = 0; e < 2 && !bad; ++e)
                    for (int f = 0; f < 2 && !bad; ++f)
                      if (b[a][e][f] == (count == 2) && b[1 - a][1 - e][1 - f] == (count == 2)) bad = true;
              if (bad) {
                set(c, false);
                locked[c] = 1;
                changed = true;
              }
            }
      }
    }
    best_carved = carved;
    best_worst = worst();
    if (!progress) break;
  }
  for (int k = 0; k < K; ++k) {
    res.poses[k].com_after = com(k);
    res.poses[k].margin_after = margin(k);
    if (!(res.poses[k].margin_after >= o.min_margin)) res.failing.push_back(k);
  }
  // The voids: boundary faces of each piece's carved voxels, outward (from carved to kept).
  res.voids.assign(pieces.size(), Mesh{});
  for (int gr = 0; gr < G; ++gr) {
    for (int c = 0; c < N; ++c)
      if (carved[c] && cand[c].grid == gr) res.carved.push_back({grids[gr].piece, cand[c].v});
    res.voids[grids[gr].piece] = carved_void_surface(grids[gr], gr, cand, carved, h, is_carved);
  }
  res.carved_volume = n_carved * hv;
  return res;
}

}  // namespace chimera
