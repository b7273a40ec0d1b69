// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/merge/remesh_seam_faces.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <iterator>
#include <queue>
#include <tuple>

#include "chimera/core/half_edge_map.hpp"

namespace chimera {

namespace {

using Vec3 = Eigen::Vector3d;
using Tri = std::array<int, 3>;

// Cosine of a triangle's smallest angle, the one opposite its shortest side (1 when degenerate).
// A larger smallest angle has a smaller cosine, so quality tests need no trigonometry.
double smallest_angle_cos(const Vec3& a, const Vec3& b, const Vec3& c) {
  double s = (b - c).squaredNorm(), x = (c - a).squaredNorm(), y = (a - b).squaredNorm();
  if (x < s) std::swap(x, s);
  if (y < s) std::swap(y, s);
  if (!(x > 0) || !(y > 0)) return 1.0;
  return std::min(1.0, (x + y - s) / (2.0 * std::sqrt(x * y)));
}


// Corner attribute of the new edge midpoint in two faces: shared when both faces agree on the
// edge's two corners, else one entry each.
template <class T, class Normalize>
std::pair<int, int> split_corner(std::vector<Tri>& FA, std::vector<T>& data, int f1, int k1, int f2, int k2,
                                 Normalize normalize) {
  const int ta = FA[f1][k1], tb = FA[f1][(k1 + 1) % 3];
  const int ub = FA[f2][k2], ua = FA[f2][(k2 + 1) % 3];
  auto mid = [&](int p, int q) {
    if (p == q) return p;
    data.push_back(normalize(T((data[p] + data[q]) / 2)));
    return static_cast<int>(data.size()) - 1;
  };
  const int x1 = mid(ta, tb);
  const int x2 = (ua == ta && ub == tb) ? x1 : mid(ua, ub);
  return {x1, x2};
}

int position(const Tri& t, int a, int b) {
  for (int k = 0; k < 3; ++k)
    if (t[k] == a && t[(k + 1) % 3] == b) return k;
  return -1;
}
int corner(const Tri& t, int v) {
  for (int k = 0; k < 3; ++k)
    if (t[k] == v) return k;
  return -1;
}

Vec3 area_normal(const Vec3& a, const Vec3& b, const Vec3& c) { return (b - a).cross(c - a); }

// cos(0.06 degrees): collapses never leave a triangle thinner than this.
constexpr double kNeedleCos = 0.9999995;
constexpr double kSplitMinAngleCos = 0.99862953;  // cos 3 degrees

// Remeshing restricted to the seam faces. Faces outside the seam and the vertices of the input are
// never modified; created vertices may be split off, collapsed and moved.
class SeamRemesher {
 public:
  SeamRemesher(GrowableMesh& w, const std::vector<int>& seam_faces, const SeamSmoothingOptions& opts)
      : w_(w), opts_(opts), nv0_(static_cast<int>(w.V.size())) {
    uv_ = !w_.FTC.empty();
    nrm_ = !w_.FN.empty();
    mat_ = !w_.FM.empty();
    seam_.assign(w_.F.size(), 0);
    dead_.assign(w_.F.size(), 0);
    for (int f : seam_faces) seam_[f] = 1;
    vdead_.assign(nv0_, 0);
    vf_.resize(nv0_);
    std::vector<char> region(nv0_, 0);
    for (int f : seam_faces)
      for (int v : w_.F[f]) region[v] = 1;
    for (size_t f = 0; f < w_.F.size(); ++f)
      for (int v : w_.F[f])
        if (region[v]) vf_[v].push_back(static_cast<int>(f));
    for (int f : seam_faces)
      for (int k = 0; k < 3; ++k) he_[half_edge(w_.F[f][k], w_.F[f][(k + 1) % 3])] = f;
    initial_seam_faces_ = static_cast<long>(seam_faces.size());
    local_sizes(region);
    find_sides();
  }

  void run(SeamRefinement& out) {
    for (int it = 0; it < opts_.remesh_iterations; ++it) {
      const int s = split_long(), c = collapse_short(), f = flip_pass();
      out.splits += s;
      out.collapses += c;
      out.flips += f;
      if (!s && !c && !f && it > 0) break;
      relax();
    }
  }

  // Compacts the arrays and fills the refinement report.
  // origin (optional) gets, per kept face, its index before compaction.
  void finish(SeamRefinement& out, std::vector<int>& seam_faces, std::vector<int>* origin = nullptr) {
    std::vector<int> vmap(w_.V.size(), -1);
    for (int v = 0; v < nv0_; ++v) vmap[v] = v;
    int next = nv0_;
    for (int v = nv0_; v < static_cast<int>(w_.V.size()); ++v)
      if (!vdead_[v]) vmap[v] = next++;
    for (int v = nv0_; v < static_cast<int>(w_.V.size()); ++v)
      if (!vdead_[v]) {
        const Sizing s = sizing(w_.V[v]);
        out.new_vertices.push_back(vmap[v]);
        out.anchors.push_back({s.a, s.b});
        out.blend.push_back(s.t);
        w_.V[vmap[v]] = w_.V[v];
        if (!w_.C.empty()) {
          const Eigen::Vector4d colour = (1 - s.t) * w_.C[s.a] + s.t * w_.C[s.b];
          w_.C.push_back(colour);
        }
      }
    w_.V.resize(next);
    if (!w_.C.empty()) {
      // Colours of created vertices were appended after the input's, in the same order.
      std::vector<Eigen::Vector4d> C(w_.C.begin(), w_.C.begin() + nv0_);
      C.insert(C.end(), w_.C.end() - (next - nv0_), w_.C.end());
      w_.C = std::move(C);
    }
    std::vector<Tri> F, FTC, FN;
    std::vector<int> FM;
    seam_faces.clear();
    for (size_t f = 0; f < w_.F.size(); ++f) {
      if (dead_[f]) continue;
      if (origin) origin->push_back(static_cast<int>(f));
      if (seam_[f]) seam_faces.push_back(static_cast<int>(F.size()));
      F.push_back({vmap[w_.F[f][0]], vmap[w_.F[f][1]], vmap[w_.F[f][2]]});
      if (uv_) FTC.push_back(w_.FTC[f]);
      if (nrm_) FN.push_back(w_.FN[f]);
      if (mat_) FM.push_back(w_.FM[f]);
    }
    w_.F = std::move(F);
    w_.FTC = std::move(FTC);
    w_.FN = std::move(FN);
    w_.FM = std::move(FM);
  }

 private:
  struct Sizing {
    double size = 0;
    int a = 0, b = 0;
    double t = 0;
  };

  // Mean length of the untouched mesh edges at every seam vertex.
  void local_sizes(const std::vector<char>& region) {
    T_.assign(nv0_, 0.0);
    double sum = 0;
    int count = 0;
    for (int v = 0; v < nv0_; ++v) {
      if (!region[v]) continue;
      double s = 0;
      int c = 0;
      for (int f : vf_[v]) {
        if (seam_[f]) continue;
        const int k = corner(w_.F[f], v);
        s += (w_.V[w_.F[f][(k + 1) % 3]] - w_.V[v]).norm() + (w_.V[w_.F[f][(k + 2) % 3]] - w_.V[v]).norm();
        c += 2;
      }
      if (c) {
        T_[v] = s / c;
        sum += T_[v];
        ++count;
      }
    }
    double fallback = count ? sum / count : 0.0;
    if (!(fallback > 0)) {  // a seam with no mesh around it: use its own mean edge length
      he_.for_each([&](std::uint64_t k, int) {
        sum += (w_.V[static_cast<int>(k >> 32)] - w_.V[static_cast<int>(k & 0xffffffffu)]).norm();
        ++count;
      });
      fallback = count ? sum / count : 1.0;
    }
    if (!(fallback > 0)) fallback = 1.0;  // all points coincide: any positive size is as good
    for (int v = 0; v < nv0_; ++v)
      if (region[v] && !(T_[v] > 0)) T_[v] = fallback;
  }

  // The seam's boundary loops (where it meets each mesh); the two largest are its two sides.
  void find_sides() {
    std::unordered_map<int, int> parent;
    std::function<int(int)> find = [&](int x) {
      auto it = parent.find(x);
      if (it == parent.end()) return parent[x] = x;
      if (it->second == x) return x;
      return it->second = find(it->second);
    };
    he_.for_each([&](std::uint64_t k, int) {
      const int a = static_cast<int>(k >> 32), b = static_cast<int>(k & 0xffffffffu);
      if (!he_.count(half_edge(b, a))) parent[find(a)] = find(b);
    });
    std::unordered_map<int, std::vector<int>> groups;
    for (const auto& [v, p] : parent) groups[find(v)].push_back(v);
    std::vector<std::vector<int>> sides;
    for (auto& [r, g] : groups) {
      std::sort(g.begin(), g.end());
      sides.push_back(std::move(g));
    }
    std::sort(sides.begin(), sides.end(), [](const auto& x, const auto& y) {
      return x.size() != y.size() ? x.size() > y.size() : x < y;
    });
    if (sides.empty()) {
      std::vector<int> all;
      for (int v = 0; v < nv0_; ++v)
        if (!vf_[v].empty()) all.push_back(v);
      sides.push_back(all);
    }
    side_a_ = sides[0];
    side_b_ = sides.size() > 1 ? sides[1] : sides[0];
    for (int v : side_a_) side_a_points_.push_back(w_.V[v]);
    for (int v : side_b_) side_b_points_.push_back(w_.V[v]);
  }

  // Target edge length at p: geometric blend of the nearest loop vertex's size on each side.
  Sizing sizing(const Vec3& p) const {
    // The loops' vertices never move, so their positions are scanned from a packed copy.
    auto nearest = [&](const std::vector<int>& side, const std::vector<Vec3>& pts, double& d) {
      std::size_t best = 0;
      double bd = (pts[0] - p).squaredNorm();
      for (std::size_t i = 1; i < pts.size(); ++i) {
        const double dv = (pts[i] - p).squaredNorm();
        if (dv < bd) {
          bd = dv;
          best = i;
        }
      }
      d = std::sqrt(bd);
      return side[best];
    };
    Sizing s;
    double da = 0, db = 0;
    s.a = nearest(side_a_, side_a_points_, da);
    s.b = nearest(side_b_, side_b_points_, db);
    s.t = da + db > 0 ? da / (da + db) : 0.0;
    s.size = std::exp((1 - s.t) * std::log(T_[s.a]) + s.t * std::log(T_[s.b]));
    return s;
  }

  // Geometric mean, like the blend: an edge from a coarse loop to a fine one aims in between.
  double target(int a, int b) const { return std::sqrt(T_[a] * T_[b]); }
  double length(int a, int b) const { return (w_.V[a] - w_.V[b]).norm(); }
  bool interior(int a, int b) const { return he_.count(half_edge(a, b)) && he_.count(half_edge(b, a)); }
  bool created(int v) const { return v >= nv0_; }

  void remove_face(int f) {
    const Tri& t = w_.F[f];
    for (int k = 0; k < 3; ++k) {
      const std::uint64_t key = half_edge(t[k], t[(k + 1) % 3]);
      if (const int* g = he_.find(key); g && *g == f) he_.erase(key);
    }
    for (int v : t) {
      auto& l = vf_[v];
      auto it = std::find(l.begin(), l.end(), f);
      if (it != l.end()) {
        *it = l.back();
        l.pop_back();
      }
    }
  }
  void add_face(int f, const Tri& t) {
    w_.F[f] = t;
    for (int k = 0; k < 3; ++k) he_[half_edge(t[k], t[(k + 1) % 3])] = f;
    for (int v : t) vf_[v].push_back(f);
  }
  int new_face(const Tri& t, const Tri& tc, const Tri& tn, int material) {
    const int f = static_cast<int>(w_.F.size());
    w_.F.push_back(t);
    if (uv_) w_.FTC.push_back(tc);
    if (nrm_) w_.FN.push_back(tn);
    if (mat_) w_.FM.push_back(material);
    seam_.push_back(1);
    dead_.push_back(0);
    for (int k = 0; k < 3; ++k) he_[half_edge(t[k], t[(k + 1) % 3])] = f;
    for (int v : t) vf_[v].push_back(f);
    return f;
  }
  std::vector<int> neighbours(int v) const {
    std::vector<int> n;
    for (int f : vf_[v])
      for (int u : w_.F[f])
        if (u != v) n.push_back(u);
    std::sort(n.begin(), n.end());
    n.erase(std::unique(n.begin(), n.end()), n.end());
    return n;
  }
  bool edge_exists(int c, int d) const {
    for (int f : vf_[c])
      for (int u : w_.F[f])
        if (u == d) return true;
    return false;
  }

  bool split(int a, int b) {
    const int f1 = he_.at(half_edge(a, b)), f2 = he_.at(half_edge(b, a));
    const int k1 = position(w_.F[f1], a, b), k2 = position(w_.F[f2], b, a);
    const int c = w_.F[f1][(k1 + 2) % 3], d = w_.F[f2][(k2 + 2) % 3];
    if (c == d) return false;  // a two-face pocket: splitting would fold it
    {
      // Splitting the edges opposite one vertex again and again halves its angle each time: on
      // a narrow band with long loop edges that ran to the split budget (1896 splits on a
      // 237-face seam, most faces degenerate). So a split may not make the smallest angle worse
      // than it was, once it is below kSplitMinAngleCos.
      const Vec3 &A = w_.V[a], &B = w_.V[b], &C = w_.V[c], &D = w_.V[d];
      const Vec3 X = 0.5 * (A + B);
      const double before = std::max(smallest_angle_cos(A, B, C), smallest_angle_cos(B, A, D));
      const double after = std::max({smallest_angle_cos(A, X, C), smallest_angle_cos(X, B, C),
                                     smallest_angle_cos(B, X, D), smallest_angle_cos(X, A, D)});
      if (after > std::max(before, kSplitMinAngleCos)) return false;
    }
    const int x = static_cast<int>(w_.V.size());
    w_.V.push_back(0.5 * (w_.V[a] + w_.V[b]));
    vdead_.push_back(0);
    vf_.emplace_back();
    T_.push_back(sizing(w_.V[x]).size);
    Tri c1{}, c2{}, c3{}, c4{}, n1{}, n2{}, n3{}, n4{};
    auto corners = [&](std::vector<Tri>& FA, auto& data, auto normalize, Tri& r1, Tri& r2, Tri& r3, Tri& r4) {
      const int ta = FA[f1][k1], tb = FA[f1][(k1 + 1) % 3], tc = FA[f1][(k1 + 2) % 3];
      const int ub = FA[f2][k2], ua = FA[f2][(k2 + 1) % 3], ud = FA[f2][(k2 + 2) % 3];
      const auto [x1, x2] = split_corner(FA, data, f1, k1, f2, k2, normalize);
      r1 = {ta, x1, tc};
      r2 = {x1, tb, tc};
      r3 = {ub, x2, ud};
      r4 = {x2, ua, ud};
    };
    if (uv_) corners(w_.FTC, w_.TC, [](const Eigen::Vector2d& t) { return t; }, c1, c2, c3, c4);
    if (nrm_)
      corners(w_.FN, w_.N, [](const Vec3& n) { return n.norm() > 0 ? Vec3(n.normalized()) : n; }, n1, n2, n3, n4);
    const int m1 = mat_ ? w_.FM[f1] : 0, m2 = mat_ ? w_.FM[f2] : 0;
    remove_face(f1);
    remove_face(f2);
    add_face(f1, {a, x, c});
    add_face(f2, {b, x, d});
    if (uv_) {
      w_.FTC[f1] = c1;
      w_.FTC[f2] = c3;
    }
    if (nrm_) {
      w_.FN[f1] = n1;
      w_.FN[f2] = n3;
    }
    new_face({x, b, c}, c2, n2, m1);
    new_face({x, a, d}, c4, n4, m2);
    return true;
  }

  int split_long() {
    using Item = std::tuple<double, int, int>;
    std::priority_queue<Item> heap;
    auto consider = [&](int a, int b) {
      if (a > b) std::swap(a, b);
      if (!interior(a, b)) return;
      const double r = length(a, b) / target(a, b);
      if (r > opts_.split_ratio) heap.emplace(r, a, b);
    };
    for (auto [a, b] : interior_edges()) consider(a, b);
    const long budget = static_cast<long>(opts_.max_vertices_per_face) * initial_seam_faces_;
    int splits = 0;
    while (!heap.empty() && static_cast<long>(w_.V.size()) - nv0_ < budget) {
      const auto [r, a, b] = heap.top();
      heap.pop();
      if (!interior(a, b) || length(a, b) / target(a, b) != r) continue;
      if (!split(a, b)) continue;
      ++splits;
      const int x = static_cast<int>(w_.V.size()) - 1;
      for (int y : neighbours(x)) consider(x, y);
    }
    return splits;
  }

  // Collapses created vertex b into a (a may be any vertex).
  bool collapse(int a, int b) {
    if (!interior(a, b)) return false;
    const int f1 = he_.at(half_edge(a, b)), f2 = he_.at(half_edge(b, a));
    const int c = w_.F[f1][(position(w_.F[f1], a, b) + 2) % 3], d = w_.F[f2][(position(w_.F[f2], b, a) + 2) % 3];
    if (c == d) return false;
    // Link condition: a and b share exactly the two opposite vertices, so no edge doubles up.
    const std::vector<int> na = neighbours(a), nb = neighbours(b);
    std::vector<int> common;
    std::set_intersection(na.begin(), na.end(), nb.begin(), nb.end(), std::back_inserter(common));
    if (common.size() != 2) return false;
    const Vec3 p = w_.V[a];
    for (int g : vf_[b]) {
      if (g == f1 || g == f2) continue;
      const Tri& t = w_.F[g];
      const int k = corner(t, b);
      const Vec3 &u = w_.V[t[(k + 1) % 3]], &v = w_.V[t[(k + 2) % 3]];
      const Vec3 before = area_normal(w_.V[b], u, v), after = area_normal(p, u, v);
      if (after.dot(before) <= 0 || smallest_angle_cos(p, u, v) > kNeedleCos) return false;
      for (int y : {t[(k + 1) % 3], t[(k + 2) % 3]})
        if (length(a, y) > opts_.split_ratio * target(a, y)) return false;
    }
    const int ka = corner(w_.F[f1], a);
    const int ta = uv_ ? w_.FTC[f1][ka] : 0, tn = nrm_ ? w_.FN[f1][ka] : 0;
    remove_face(f1);
    remove_face(f2);
    dead_[f1] = dead_[f2] = 1;
    const std::vector<int> around = vf_[b];
    for (int g : around) {
      Tri t = w_.F[g];
      const int k = corner(t, b);
      t[k] = a;
      remove_face(g);
      add_face(g, t);
      if (uv_) w_.FTC[g][k] = ta;
      if (nrm_) w_.FN[g][k] = tn;
    }
    vdead_[b] = 1;
    return true;
  }

  int collapse_short() {
    std::vector<std::tuple<double, int, int>> edges;
    for (auto [a, b] : interior_edges()) {
      if (!created(a) && !created(b)) continue;
      const double l = length(a, b);
      if (l < opts_.collapse_ratio * target(a, b)) edges.emplace_back(l, a, b);
    }
    std::sort(edges.begin(), edges.end());
    int collapses = 0;
    for (auto [l, a, b] : edges) {
      if (vdead_[a] || vdead_[b]) continue;
      if (!created(b)) std::swap(a, b);  // b, the one removed, is always a created vertex
      if (collapse(a, b)) ++collapses;
    }
    return collapses;
  }

  int flip_pass() {
    int flips = 0;
    for (auto [a, b] : interior_edges()) {
      if (!interior(a, b)) continue;
      const int f1 = he_.at(half_edge(a, b)), f2 = he_.at(half_edge(b, a));
      const int k1 = position(w_.F[f1], a, b), k2 = position(w_.F[f2], b, a);
      const int c = w_.F[f1][(k1 + 2) % 3], d = w_.F[f2][(k2 + 2) % 3];
      // An untouched stretch of the bridge keeps the optimum the search found.
      if (!created(a) && !created(b) && !created(c) && !created(d)) continue;
      if (c == d || edge_exists(c, d)) continue;
      const Vec3 &A = w_.V[a], &B = w_.V[b], &C = w_.V[c], &D = w_.V[d];
      const double before = std::max(smallest_angle_cos(A, B, C), smallest_angle_cos(B, A, D));
      const double after = std::max(smallest_angle_cos(A, D, C), smallest_angle_cos(D, B, C));
      if (!(after < before - 1e-9)) continue;  // the smaller minimum angle must grow
      const Vec3 n = area_normal(A, B, C) + area_normal(B, A, D);
      if (area_normal(A, D, C).dot(n) <= 0 || area_normal(D, B, C).dot(n) <= 0) continue;
      Tri t1{}, t2{}, u1{}, u2{};
      if (uv_) {
        t1 = {w_.FTC[f1][k1], w_.FTC[f2][(k2 + 2) % 3], w_.FTC[f1][(k1 + 2) % 3]};
        t2 = {w_.FTC[f2][(k2 + 2) % 3], w_.FTC[f2][k2], w_.FTC[f1][(k1 + 2) % 3]};
      }
      if (nrm_) {
        u1 = {w_.FN[f1][k1], w_.FN[f2][(k2 + 2) % 3], w_.FN[f1][(k1 + 2) % 3]};
        u2 = {w_.FN[f2][(k2 + 2) % 3], w_.FN[f2][k2], w_.FN[f1][(k1 + 2) % 3]};
      }
      remove_face(f1);
      remove_face(f2);
      add_face(f1, {a, d, c});
      add_face(f2, {d, b, c});
      if (uv_) {
        w_.FTC[f1] = t1;
        w_.FTC[f2] = t2;
      }
      if (nrm_) {
        w_.FN[f1] = u1;
        w_.FN[f2] = u2;
      }
      ++flips;
    }
    return flips;
  }

  // Tangential relaxation of the created vertices towards their neighbours' centroid, refused
  // where it would flip a face; then their target sizes follow them.
  void relax() {
    for (int x = nv0_; x < static_cast<int>(w_.V.size()); ++x) {
      if (vdead_[x]) continue;
      const std::vector<int> nb = neighbours(x);
      if (nb.empty()) continue;
      Vec3 centroid = Vec3::Zero(), normal = Vec3::Zero();
      for (int u : nb) centroid += w_.V[u];
      centroid /= static_cast<double>(nb.size());
      for (int f : vf_[x]) normal += area_normal(w_.V[w_.F[f][0]], w_.V[w_.F[f][1]], w_.V[w_.F[f][2]]);
      if (normal.norm() == 0) continue;
      normal.normalize();
      Vec3 step = centroid - w_.V[x];
      step -= step.dot(normal) * normal;
      const Vec3 p = w_.V[x] + 0.5 * step;
      bool ok = true;
      for (int f : vf_[x]) {
        const Tri& t = w_.F[f];
        const int k = corner(t, x);
        const Vec3 &u = w_.V[t[(k + 1) % 3]], &v = w_.V[t[(k + 2) % 3]];
        if (area_normal(p, u, v).dot(area_normal(w_.V[x], u, v)) <= 0) ok = false;
      }
      if (ok) w_.V[x] = p;
    }
    for (int x = nv0_; x < static_cast<int>(w_.V.size()); ++x)
      if (!vdead_[x]) T_[x] = sizing(w_.V[x]).size;
  }

  std::vector<std::pair<int, int>> interior_edges() const {
    // Sorted as packed keys (a, b >= 0, so the order is that of the pairs): deterministic,
    // whatever the hash does, and cheaper to sort than pairs.
    std::vector<std::uint64_t> keys;
    he_.for_each([&](std::uint64_t k, int) {
      const int a = static_cast<int>(k >> 32), b = static_cast<int>(k & 0xffffffffu);
      if (a < b && he_.count(half_edge(b, a))) keys.push_back(k);
    });
    std::sort(keys.begin(), keys.end());
    std::vector<std::pair<int, int>> edges(keys.size());
    for (std::size_t i = 0; i < keys.size(); ++i)
      edges[i] = {static_cast<int>(keys[i] >> 32), static_cast<int>(keys[i] & 0xffffffffu)};
    return edges;
  }

  GrowableMesh& w_;
  const SeamSmoothingOptions& opts_;
  const int nv0_;
  bool uv_ = false, nrm_ = false, mat_ = false;
  long initial_seam_faces_ = 0;
  std::vector<char> seam_, dead_, vdead_;
  std::vector<std::vector<int>> vf_;
  HalfEdgeMap he_;
  std::vector<double> T_;
  std::vector<int> side_a_, side_b_;
  std::vector<Vec3> side_a_points_, side_b_points_;
};

}  // namespace

std::vector<int> remesh_seam_faces(GrowableMesh& w, std::vector<int>& seam_faces, const SeamSmoothingOptions& opts,
                                   SeamRefinement& out) {
  SeamRemesher remesher(w, seam_faces, opts);
  remesher.run(out);
  std::vector<int> origin;
  remesher.finish(out, seam_faces, &origin);
  return origin;
}

}  // namespace chimera
