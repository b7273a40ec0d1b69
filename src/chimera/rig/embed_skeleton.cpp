// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/rig/embed_skeleton.hpp"

#include "chimera/rig/reduce_template.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <stdexcept>

#include "chimera/core/closest_point_index.hpp"
#include "chimera/core/geometry.hpp"
#include "chimera/core/ray_triangle.hpp"
#include "chimera/core/shortest_paths.hpp"
#include "chimera/core/winding_number.hpp"
#include "chimera/core/point_segment_distance.hpp"

namespace chimera {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
using Vec3 = Eigen::Vector3d;

// Distance along the ray o + t d (t > 0) to the first triangle hit, or inf.
double ray_hit(const MatrixX3d& V, const MatrixX3i& F, const Vec3& o, const Vec3& d) {
  double best = kInf;
  for (int f = 0; f < F.rows(); ++f)
    if (const auto h = ray_triangle_intersection(o, d, V.row(F(f, 0)), V.row(F(f, 1)), V.row(F(f, 2))))
      best = std::min(best, h->t);
  return best;
}

}  // namespace

int EmbedResult::num_inside() const {
  int k = 0;
  for (const JointReport& j : joints) k += j.inside ? 1 : 0;
  return k;
}

namespace {

// ---------------------------------------------------------------------------------------------
// The search graph: live (unpruned) medial-graph nodes with all-pairs shortest paths.

struct SearchGraph {
  std::vector<int> node;              // search index -> medial-graph node
  std::vector<std::vector<int>> adj;  // in search indices
  MatrixX3d P;
  std::vector<double> weight;         // length each node stands for (half its edges)
  std::vector<float> dist;            // n*n geodesic distances
  std::vector<int> pred;              // n*n: predecessor of j on the shortest path from i
  std::vector<double> end_dist;       // geodesic distance to the nearest end (degree 1)
  std::vector<double> junction_dist;  // ... to the nearest junction (degree >= 3)
  double ymin = 0.0;
  int n = 0;
  double d(int i, int j) const { return dist[static_cast<size_t>(i) * n + j]; }
  // Nodes of the shortest path from i to j, i first.
  std::vector<int> path(int i, int j) const {
    std::vector<int> p;
    if (!std::isfinite(d(i, j))) return p;
    for (int k = j; k != i; k = pred[static_cast<size_t>(i) * n + k]) p.push_back(k);
    p.push_back(i);
    std::reverse(p.begin(), p.end());
    return p;
  }
};

// Geodesic distances from the nearest of `sources` over the search graph, with predecessors.
ShortestPaths geodesics(const SearchGraph& s, const std::vector<int>& sources) {
  return shortest_paths(s.n, sources, [&](int i, auto&& visit) {
    for (int j : s.adj[i]) visit(j, (s.P.row(i) - s.P.row(j)).norm());
  });
}

SearchGraph search_graph(const MedialGraph& g) {
  SearchGraph s;
  std::vector<int> to_search(g.num_nodes(), -1);
  for (int i = 0; i < g.num_nodes(); ++i)
    if (!g.pruned[i]) to_search[i] = static_cast<int>(s.node.size()), s.node.push_back(i);
  s.n = static_cast<int>(s.node.size());
  s.P.resize(s.n, 3);
  s.adj.assign(s.n, {});
  for (int k = 0; k < s.n; ++k) {
    s.P.row(k) = g.P.row(s.node[k]);
    for (int m : g.adj[s.node[k]])
      if (to_search[m] >= 0) s.adj[k].push_back(to_search[m]);
  }
  s.weight.assign(s.n, 0.0);
  for (int k = 0; k < s.n; ++k)
    for (int m : s.adj[k]) s.weight[k] += 0.5 * (s.P.row(k) - s.P.row(m)).norm();
  s.dist.assign(static_cast<size_t>(s.n) * s.n, kInf);
  s.pred.assign(static_cast<size_t>(s.n) * s.n, -1);
  for (int i = 0; i < s.n; ++i) {
    const ShortestPaths sp = geodesics(s, {i});
    for (int j = 0; j < s.n; ++j) {
      s.dist[static_cast<size_t>(i) * s.n + j] = static_cast<float>(sp.distance[j]);
      s.pred[static_cast<size_t>(i) * s.n + j] = sp.predecessor[j];
    }
  }
  std::vector<int> ends, junctions;
  for (int k = 0; k < s.n; ++k) {
    if (s.adj[k].size() <= 1) ends.push_back(k);
    if (s.adj[k].size() >= 3) junctions.push_back(k);
  }
  s.end_dist = ends.empty() ? std::vector<double>(s.n, 0.0) : geodesics(s, ends).distance;
  s.junction_dist = junctions.empty() ? std::vector<double>(s.n, 0.0) : geodesics(s, junctions).distance;
  s.ymin = s.n ? s.P.col(1).minCoeff() : 0.0;
  return s;
}

// ---------------------------------------------------------------------------------------------
// Discrete penalties (Pinocchio section 3.2). H is the mesh height: every length is divided by it.

struct Problem {
  const SkeletonTemplate& t;
  const ReducedSkeleton& r;
  const SearchGraph& s;
  const EmbedOptions& o;
  double H;
  Vec3 box_min, box_size;
};

// Unary terms of a reduced joint at node c: feet at the bottom, ends at graph ends, branch joints
// at graph junctions, the correct side of the symmetry plane, and a loose positional prior.
double unary_penalty(const Problem& p, int rj, int c) {
  const TemplateJoint& tj = p.t.joints[p.r.joints[rj]];
  const Vec3 x = p.s.P.row(c).transpose();
  double e = 0.0;
  const int nchildren = static_cast<int>(p.t.children(p.r.joints[rj]).size());
  if (tj.foot) e += p.o.w_foot * (x.y() - p.s.ymin) / p.H;                  // feet at the bottom
  if (nchildren == 0) e += p.o.w_end * p.s.end_dist[c] / p.H;               // ends at graph ends
  if (nchildren >= 2) e += p.o.w_junction * p.s.junction_dist[c] / p.H;     // branches at junctions
  // Sided joints on their own side of the symmetry plane x = 0 (+X is left), midline joints on it.
  if (tj.position.x() != 0.0) {
    const double side = tj.position.x() > 0 ? 1.0 : -1.0;
    e += p.o.w_side * std::max(0.0, -side * x.x()) / p.H;
  } else {
    e += p.o.w_midline * std::abs(x.x()) / p.H;
  }
  // The template stretched over the bounding box; generous free zone, so that it only breaks ties
  // between otherwise similar embeddings.
  const Vec3 q = p.box_min + Vec3(0.5 * p.box_size.x() + tj.position.x() * p.H,
                                  tj.position.y() * p.box_size.y(),
                                  0.5 * p.box_size.z() + tj.position.z() * p.H);
  const double dq = std::max(0.0, (x - q).norm() / p.H - 0.15);
  e += p.o.w_prior * std::min(dq * dq * 10.0, 1.0);
  return e;
}

// Bone terms of reduced bone b from node u to node v: length ratio, direction, detour.
double bone_penalty(const Problem& p, int b, int u, int v) {
  const ReducedBone& rb = p.r.bones[b];
  if (u == v) return 1e3;  // zero-length bones
  const double L = p.s.d(u, v);
  if (!std::isfinite(L)) return kInf;
  const Vec3 dv = (p.s.P.row(v) - p.s.P.row(u)).transpose();
  const double straight = dv.norm();
  double e = 0.0;
  const double ratio = L / (rb.length * p.H);
  // An optional chain (a tail) shorter than half the template's is a stub of the body, not a
  // tail: leave it to the "dropped" option.
  if (rb.optional && ratio < 0.5) return kInf;
  e += p.o.w_length * std::pow(std::log(std::max(ratio, 1e-6)), 2);       // bone length
  if (straight > 1e-12) {
    const double angle = std::acos(std::clamp(dv.dot(rb.direction) / straight, -1.0, 1.0));
    e += p.o.w_direction * std::pow(std::max(0.0, angle - rb.tolerance), 2);  // orientation
  }
  e += p.o.w_detour * std::max(0.0, L / std::max(straight, 1e-12) - 1.0);      // detour
  return e;
}

struct Embedding {
  std::vector<int> node;     // reduced joint -> search node (-1: dropped optional chain)
  double cost = kInf;
};

// Symmetry: a reduced joint and its mirror at mirrored places with equally long bones.
double symmetry_penalty(const Problem& p, const Embedding& e, int rj) {
  const int m = p.r.mirror[rj];
  if (m == rj || e.node[rj] < 0 || e.node[m] < 0) return 0.0;
  const Vec3 a = p.s.P.row(e.node[rj]).transpose();
  Vec3 b = p.s.P.row(e.node[m]).transpose();
  b.x() = -b.x();
  double pen = ((a - b).norm() / p.H) * 2.0;
  const int ba = p.r.bone_to[rj], bb = p.r.bone_to[m];
  if (ba >= 0 && bb >= 0) {
    const int pa = e.node[p.r.bones[ba].parent], pb = e.node[p.r.bones[bb].parent];
    if (pa >= 0 && pb >= 0) {
      const double la = p.s.d(pa, e.node[rj]), lb = p.s.d(pb, e.node[m]);
      if (la > 0 && lb > 0 && std::isfinite(la) && std::isfinite(lb)) pen += std::pow(std::log(la / lb), 2);
    }
  }
  return 0.5 * p.o.w_symmetry * pen;  // counted from both sides
}

// Full cost of an embedding, including the terms the tree search cannot see: symmetry and
// graph paths shared by two bones (except at their common joint).
double total_cost(const Problem& p, const Embedding& e) {
  const int nr = static_cast<int>(p.r.joints.size());
  double c = 0.0;
  std::vector<int> use(p.s.n, 0);
  for (int rj = 0; rj < nr; ++rj) {
    if (e.node[rj] < 0) {
      c += p.o.optional_cost / 2.0;  // dropped chains pay once per reduced joint
      continue;
    }
    c += unary_penalty(p, rj, e.node[rj]);
    c += symmetry_penalty(p, e, rj);
    const int b = p.r.bone_to[rj];
    if (b < 0) continue;
    const int u = e.node[p.r.bones[b].parent];
    c += bone_penalty(p, b, u, e.node[rj]);
    const std::vector<int> path = p.s.path(u, e.node[rj]);
    for (size_t k = 1; k < path.size(); ++k) ++use[path[k]];
  }
  // Two joints on one node (Pinocchio's zero-length bones and coinciding limbs).
  for (int a = 0; a < nr; ++a)
    for (int b = a + 1; b < nr; ++b)
      if (e.node[a] >= 0 && e.node[a] == e.node[b]) c += p.o.w_same_node;
  double shared = 0.0;
  for (int k = 0; k < p.s.n; ++k)
    if (use[k] > 1) shared += (use[k] - 1) * p.s.weight[k];
  return c + p.o.w_shared * shared / p.H;
}

// Tree dynamic programme over the reduced skeleton with unary and bone terms, then coordinate
// descent on the full cost (Pinocchio searches with A*; the curve skeleton's graph is small
// enough for an exact tree search plus a local refinement of the coupled terms).
// Coordinate descent with the coupled terms (the parent-child path sharing the tree search
// cannot see). Block moves first: a joint to another candidate with its whole subtree re-chosen
// as the tree search would for that candidate (arg); then single-joint moves. At most
// p.o.sweeps sweeps, stopping when one changes nothing.
void descend_coupled_terms(const Problem& p, const std::vector<std::vector<int>>& kids,
                           const std::vector<std::vector<int>>& cand, const std::vector<std::vector<int>>& arg,
                           Embedding& e) {
  const int nr = static_cast<int>(p.r.joints.size());
  std::vector<std::vector<int>> subtree(nr);  // descendants in increasing (parent-first) order
  for (int rj = nr - 1; rj >= 0; --rj) {
    for (int k : kids[rj]) {
      subtree[rj].push_back(k);
      subtree[rj].insert(subtree[rj].end(), subtree[k].begin(), subtree[k].end());
    }
    std::sort(subtree[rj].begin(), subtree[rj].end());
  }
  std::vector<int> parent_of(nr, -1);
  for (const ReducedBone& b : p.r.bones) parent_of[b.child] = b.parent;
  for (int sweep = 0; sweep < p.o.sweeps; ++sweep) {
    bool changed = false;
    for (int rj = 0; rj < nr; ++rj) {
      if (e.node[rj] < 0 || subtree[rj].empty()) continue;
      for (size_t i = 0; i < cand[rj].size(); ++i) {
        if (cand[rj][i] == e.node[rj]) continue;
        Embedding trial = e;
        std::vector<int> ch(nr, -1);
        ch[rj] = static_cast<int>(i);
        trial.node[rj] = cand[rj][i];
        for (int k : subtree[rj]) {
          const int pc = ch[parent_of[k]];
          ch[k] = pc < 0 ? -1 : arg[k][pc];
          trial.node[k] = ch[k] < 0 ? -1 : cand[k][ch[k]];
        }
        const double tc = total_cost(p, trial);
        if (tc < e.cost - 1e-12) e = trial, e.cost = tc, changed = true;
      }
    }
    for (int rj = 0; rj < nr; ++rj) {
      if (e.node[rj] < 0) continue;
      for (int c : cand[rj]) {
        if (c == e.node[rj]) continue;
        Embedding trial = e;
        trial.node[rj] = c;
        const double tc = total_cost(p, trial);
        if (tc < e.cost - 1e-12) e = trial, e.cost = tc, changed = true;
      }
    }
    if (!changed) break;
  }
}

Embedding discrete_embedding(const Problem& p) {
  const int nr = static_cast<int>(p.r.joints.size());
  const int n = p.s.n;
  std::vector<std::vector<int>> cand(nr);
  std::vector<std::vector<double>> unary(nr, std::vector<double>(n));
  for (int rj = 0; rj < nr; ++rj) {
    for (int c = 0; c < n; ++c) unary[rj][c] = unary_penalty(p, rj, c);
    std::vector<int> order(n);
    std::iota(order.begin(), order.end(), 0);
    const int k = std::min(n, std::max(8, p.o.candidates));
    std::partial_sort(order.begin(), order.begin() + k, order.end(),
                      [&](int a, int b) { return unary[rj][a] < unary[rj][b]; });
    cand[rj].assign(order.begin(), order.begin() + k);
  }
  // Children of each reduced joint, and a post-order.
  std::vector<std::vector<int>> kids(nr);
  for (const ReducedBone& b : p.r.bones) kids[b.parent].push_back(b.child);
  // sub[rj][i]: best cost of the subtree at rj with rj on cand[rj][i]; arg[child][i] its choice.
  std::vector<std::vector<double>> sub(nr);
  std::vector<std::vector<int>> arg(nr);
  std::vector<int> stamp(n, -1);
  int stamp_id = 0;
  // Graph length that the paths u -> a and u -> b share: both run down u's shortest-path tree
  // until they part at the deepest common node.
  auto shared_length = [&](int u, int a, int b) {
    ++stamp_id;
    for (int k = a; k >= 0 && k != u; k = p.s.pred[static_cast<size_t>(u) * n + k]) stamp[k] = stamp_id;
    for (int k = b; k >= 0 && k != u; k = p.s.pred[static_cast<size_t>(u) * n + k])
      if (stamp[k] == stamp_id) return static_cast<double>(p.s.d(u, k));
    return 0.0;
  };
  const int M = 6;  // best options per child entering the joint choice among siblings
  for (int rj = nr - 1; rj >= 0; --rj) {  // children have larger indices than their parents
    sub[rj].assign(cand[rj].size(), 0.0);
    for (size_t i = 0; i < cand[rj].size(); ++i) sub[rj][i] = unary[rj][cand[rj][i]];
    const std::vector<int>& ks = kids[rj];
    for (int k : ks) arg[k].assign(cand[rj].size(), -1);
    if (ks.empty()) continue;
    for (size_t i = 0; i < cand[rj].size(); ++i) {
      const int u = cand[rj][i];
      // Each child's M best candidates on its own (subtree plus bone), -1 meaning "dropped".
      std::vector<std::vector<std::pair<double, int>>> opt(ks.size());
      for (size_t q = 0; q < ks.size(); ++q) {
        const int k = ks[q], b = p.r.bone_to[k];
        std::vector<std::pair<double, int>>& o = opt[q];
        for (size_t j = 0; j < cand[k].size(); ++j) {
          const double c = sub[k][j] + bone_penalty(p, b, u, cand[k][j]);
          if (std::isfinite(c)) o.emplace_back(c, static_cast<int>(j));
        }
        const size_t keep = std::min<size_t>(M, o.size());
        std::partial_sort(o.begin(), o.begin() + keep, o.end());
        o.resize(keep);
        if (p.r.bones[b].optional) o.emplace_back(p.o.optional_cost, -1);
      }
      // Siblings chosen together: paths shared between them, and mirror pairs' symmetry.
      std::vector<size_t> pick(ks.size(), 0);
      double best = kInf;
      std::vector<int> best_pick(ks.size(), -1);
      bool empty = false;
      for (const auto& o : opt) empty = empty || o.empty();
      if (empty) {
        sub[rj][i] = kInf;
        continue;
      }
      // The pair terms depend on two siblings' options only, so they are tabulated once rather
      // than for each of the (M+1)^siblings combinations; the three terms are kept apart and
      // summed in the same order as before, so that the costs are the same to the last bit.
      const size_t nk = ks.size();
      std::vector<std::vector<std::array<double, 3>>> pair_terms(nk * nk);
      for (size_t a = 0; a < nk; ++a)
        for (size_t b = a + 1; b < nk; ++b) {
          std::vector<std::array<double, 3>>& tab = pair_terms[a * nk + b];
          tab.assign(opt[a].size() * opt[b].size(), {0.0, 0.0, 0.0});
          for (size_t ia = 0; ia < opt[a].size(); ++ia) {
            const int ja = opt[a][ia].second;
            if (ja < 0) continue;
            const int na = cand[ks[a]][ja];
            for (size_t ib = 0; ib < opt[b].size(); ++ib) {
              const int jb = opt[b][ib].second;
              if (jb < 0) continue;
              const int nb = cand[ks[b]][jb];
              std::array<double, 3>& t = tab[ia * opt[b].size() + ib];
              t[0] = p.o.w_shared * shared_length(u, na, nb) / p.H;
              if (na == nb) t[1] = p.o.w_same_node;
              if (p.r.mirror[ks[a]] == ks[b]) {
                Vec3 mb = p.s.P.row(nb).transpose();
                mb.x() = -mb.x();
                double pen = 2.0 * (p.s.P.row(na).transpose() - mb).norm() / p.H;
                const double la = p.s.d(u, na), lb = p.s.d(u, nb);
                if (la > 0 && lb > 0) pen += std::pow(std::log(la / lb), 2);
                t[2] = p.o.w_symmetry * pen;
              }
            }
          }
        }
      for (;;) {
        double c = 0.0;
        for (size_t q = 0; q < nk; ++q) c += opt[q][pick[q]].first;
        for (size_t a = 0; a < nk && c < best; ++a) {
          if (opt[a][pick[a]].second < 0) continue;
          for (size_t b = a + 1; b < nk; ++b) {
            if (opt[b][pick[b]].second < 0) continue;
            const std::array<double, 3>& t = pair_terms[a * nk + b][pick[a] * opt[b].size() + pick[b]];
            c += t[0];
            c += t[1];  // adding a zero term leaves c (non-negative) unchanged, as skipping it did
            c += t[2];
          }
        }
        if (c < best) {
          best = c;
          for (size_t q = 0; q < ks.size(); ++q) best_pick[q] = opt[q][pick[q]].second;
        }
        size_t q = 0;
        while (q < ks.size() && ++pick[q] == opt[q].size()) pick[q++] = 0;
        if (q == ks.size()) break;
      }
      sub[rj][i] += best;
      for (size_t q = 0; q < ks.size(); ++q) arg[ks[q]][i] = best_pick[q];
    }
  }
  Embedding e;
  e.node.assign(nr, -1);
  const auto root_best = std::min_element(sub[0].begin(), sub[0].end());
  if (root_best == sub[0].end() || !std::isfinite(*root_best)) return e;
  std::vector<int> choice(nr, -1);
  choice[0] = static_cast<int>(root_best - sub[0].begin());
  for (int rj = 0; rj < nr; ++rj) {
    if (choice[rj] < 0) continue;
    e.node[rj] = cand[rj][choice[rj]];
    for (int k : kids[rj]) choice[k] = arg[k][choice[rj]];
  }
  // A dropped optional chain drops its whole subtree.
  for (int rj = 1; rj < nr; ++rj)
    if (e.node[p.r.bones[p.r.bone_to[rj]].parent] < 0) e.node[rj] = -1;
  e.cost = total_cost(p, e);

  descend_coupled_terms(p, kids, cand, arg, e);
  return e;
}

// ---------------------------------------------------------------------------------------------
// Continuous refinement: the degree-2 joints of each chain slide along the embedded path.

struct Polyline {
  std::vector<Vec3> pts;
  std::vector<double> s;  // cumulative arc length
  std::vector<int> degree;  // of each point in the medial graph, pruned branches included
  Vec3 at(double t) const {
    if (pts.size() == 1 || t <= 0) return pts.front();
    if (t >= s.back()) return pts.back();
    const size_t k = std::upper_bound(s.begin(), s.end(), t) - s.begin();
    const double a = (t - s[k - 1]) / std::max(s[k] - s[k - 1], 1e-300);
    return (1 - a) * pts[k - 1] + a * pts[k];
  }
};

// Penalty of one template bone (prev -> joint) placed from x0 to x1, with the chain's embedded to
// template length ratio `scale`: bone length (log ratio) and direction beyond its tolerance.
double refined_bone_penalty(const TemplateJoint& j, const TemplateJoint& prev, const Vec3& x0,
                            const Vec3& x1, double scale, const EmbedOptions& o) {
  const Vec3 tdir = j.position - prev.position;
  const double tl = tdir.norm() * scale;
  const Vec3 d = x1 - x0;
  const double l = d.norm();
  double e = o.w_length * std::pow(std::log(std::max(l, 1e-9 * tl) / tl), 2);
  if (l > 1e-12) {
    const double angle = std::acos(std::clamp(d.dot(tdir) / (l * tdir.norm()), -1.0, 1.0));
    e += 0.5 * o.w_direction * std::pow(std::max(0.0, angle - j.tolerance_deg * M_PI / 180.0), 2);
  }
  return e;
}

// Arc length of the first side branch along the path (away from both ends), or -1. Heads sit
// where the ears, horns or jaw branch off the neck-to-snout path, which matters when the path runs
// on through a trunk or a beak far beyond the skull.
double first_junction(const Polyline& path) {
  const double L = path.s.back();
  for (size_t k = 1; k + 1 < path.pts.size(); ++k)
    if (path.degree[k] >= 3 && path.s[k] > 0.1 * L && path.s[k] < 0.9 * L) return path.s[k];
  return -1.0;
}

// Chain DP over arc-length samples: joints stay in order along the path (Pinocchio's continuous
// step optimizes free 3-D positions; restricting them to the medial curve keeps them inside).
std::vector<Vec3> refine_chain(const SkeletonTemplate& t, const ReducedBone& b, int start_joint,
                               const Polyline& path, double H, const EmbedOptions& o) {
  const int m = static_cast<int>(b.chain.size());
  std::vector<Vec3> out(m);
  out.back() = path.pts.back();
  if (m == 1) return out;
  const double L = path.s.back();
  const double scale = L / std::max(b.length, 1e-12);
  const int S = std::max(8, o.samples);
  std::vector<Vec3> xs(S + 1);
  for (int k = 0; k <= S; ++k) xs[k] = path.at(L * k / S);
  // Per-joint, per-sample terms: the head's pull towards the first side branch.
  std::vector<std::vector<double>> unary(m, std::vector<double>(S + 1, 0.0));
  const double tj = first_junction(path);
  for (int i = 0; i + 1 < m; ++i) {
    const TemplateJoint& j = t.joints[b.chain[i]];
    // Sided joints at least halfway out to their template's distance from the symmetry plane:
    // a hip or shoulder sits where the limb's curve has left the midline junction.
    if (j.position.x() != 0.0) {
      const double side = j.position.x() > 0 ? 1.0 : -1.0;
      const double want = 0.5 * std::abs(j.position.x()) * H;
      for (int k = 0; k <= S; ++k) unary[i][k] += o.w_side * std::max(0.0, want - side * xs[k].x()) / H;
    }
    if (j.label != "head" || j.parent < 0 || t.joints[j.parent].label != "neck" || tj < 0) continue;
    const double sigma = 0.03 * H;
    for (int k = 0; k <= S; ++k) unary[i][k] = -o.w_head_junction * std::exp(-std::pow((L * k / S - tj) / sigma, 2));
  }
  // cost[i][k]: best cost of bones up to chain joint i with joint i at sample k.
  std::vector<std::vector<double>> cost(m, std::vector<double>(S + 1, kInf));
  std::vector<std::vector<int>> from(m, std::vector<int>(S + 1, -1));
  const TemplateJoint& j0 = t.joints[start_joint];
  for (int k = 1; k < S; ++k)
    cost[0][k] = unary[0][k] + refined_bone_penalty(t.joints[b.chain[0]], j0, xs[0], xs[k], scale, o);
  for (int i = 1; i < m; ++i) {
    const TemplateJoint& ji = t.joints[b.chain[i]];
    const TemplateJoint& jp = t.joints[b.chain[i - 1]];
    const int lo = i + 1, hi = (i == m - 1) ? S : S - 1;
    for (int k = lo; k <= hi; ++k) {
      if (i == m - 1 && k != S) continue;  // the chain's end is fixed
      for (int q = i; q < k; ++q) {
        if (!std::isfinite(cost[i - 1][q])) continue;
        const double c = cost[i - 1][q] + unary[i][k] + refined_bone_penalty(ji, jp, xs[q], xs[k], scale, o);
        if (c < cost[i][k]) cost[i][k] = c, from[i][k] = q;
      }
    }
  }
  int k = S;
  for (int i = m - 1; i >= 0; --i) {
    out[i] = xs[k];
    k = from[i][k];
    if (k < 0 && i > 0) {  // no feasible ordering (too few samples): fall back to proportions
      double acc = 0.0;
      int prev = start_joint;
      for (int q = 0; q < m; ++q) {
        acc += (t.joints[b.chain[q]].position - t.joints[prev].position).norm();
        out[q] = path.at(L * acc / std::max(b.length, 1e-12));
        prev = b.chain[q];
      }
      return out;
    }
  }
  return out;
}

}  // namespace

Result<EmbedResult> embed_skeleton(const MatrixX3d& V, const MatrixX3i& F, const CurveSkeleton& cs,
                                   const SkeletonTemplate& t, const EmbedOptions& opts) {
  if (const std::string why = validate_template(t); !why.empty()) return bad_input("", "bad template: " + why);
  if (cs.num_nodes() < 2) return bad_input("", "curve skeleton has fewer than 2 nodes");
  return guard("", [&]() -> EmbedResult {
    const MedialGraph g = medial_graph(V, F, cs, opts.graph);
    const SearchGraph s = search_graph(g);
    const ReducedSkeleton r = reduce_template(t);
    if (s.n < static_cast<int>(r.joints.size()))
      throw InputError("the curve skeleton is too small to hold the template");
    const Box box = bounding_box(V);
    const Problem p{t, r, s, opts, g.height, box.min, box.size()};
    Embedding e = discrete_embedding(p);
    if (e.node[0] < 0 || !std::isfinite(e.cost))
      throw InputError("the " + std::string(to_string(t.character_class)) +
                       " template cannot be embedded in this mesh");
    // Place every template joint.
    std::vector<Vec3> pos(t.size(), Vec3::Zero());
    std::vector<bool> placed(t.size(), false), reduced_flag(t.size(), false);
    for (int rj = 0; rj < static_cast<int>(r.joints.size()); ++rj)
      if (e.node[rj] >= 0) {
        pos[r.joints[rj]] = s.P.row(e.node[rj]).transpose();
        placed[r.joints[rj]] = true;
        reduced_flag[r.joints[rj]] = true;
      }
    for (const ReducedBone& b : r.bones) {
      const int u = e.node[b.parent], v = e.node[b.child];
      if (u < 0 || v < 0) continue;
      Polyline pl;
      for (int k : s.path(u, v)) {
        if (!pl.pts.empty()) pl.s.push_back(pl.s.back() + (s.P.row(k).transpose() - pl.pts.back()).norm());
        else pl.s.push_back(0.0);
        pl.pts.push_back(s.P.row(k).transpose());
        pl.degree.push_back(g.degree(s.node[k]));
      }
      const std::vector<Vec3> xs = refine_chain(t, b, r.joints[b.parent], pl, g.height, opts);
      for (size_t i = 0; i < b.chain.size(); ++i) pos[b.chain[i]] = xs[i], placed[b.chain[i]] = true;
    }

    // A curve-skeleton node can lie just outside a thin, bent part (a tail). Move such joints to
    // the middle of the chord through the part along the inward normal at their closest point,
    // unless that lands on the wrong side of (or, for midline joints, off) the symmetry plane or far
    // away; then to the nearest
    // graph node that is inside, on their own side.
    std::vector<bool> moved(t.size(), false);
    const Box mbox = bounding_box(V);
    std::optional<ClosestPointIndex> surface;  // the report and the moves below need it
    if (opts.report) surface.emplace(V, F);
    for (int j = 0; j < t.size(); ++j) {
      if (!opts.report || !placed[j] || winding_number(V, F, pos[j]) > 0.5) continue;
      const double side = t.joints[j].position.x();
      const ClosestPointIndex::Hit h = surface->closest(pos[j]);
      const Vec3 q = h.point;
      if (const int f = h.face; f >= 0) {
        const Vec3 a = V.row(F(f, 0)).transpose(), b = V.row(F(f, 1)).transpose(), c = V.row(F(f, 2)).transpose();
        const Vec3 n = (b - a).cross(c - a).normalized();  // outward for a consistently oriented mesh
        const Vec3 o = q - n * (1e-9 * mbox.diagonal());
        const double hit = ray_hit(V, F, o, -n);
        if (std::isfinite(hit)) {
          const Vec3 fixed = o - n * (0.5 * hit);
          const bool right_side = side != 0.0 ? side * fixed.x() >= 0.0 : std::abs(fixed.x()) < 0.02 * g.height;
          if (right_side && (fixed - pos[j]).norm() < 0.1 * g.height &&
              winding_number(V, F, fixed) > 0.5)
            pos[j] = fixed, moved[j] = true;
        }
      }
      if (moved[j]) continue;
      std::vector<std::pair<double, int>> near;
      for (int k = 0; k < s.n; ++k) {
        const Vec3 x = s.P.row(k).transpose();
        if (side * x.x() >= 0.0) near.emplace_back((x - pos[j]).norm(), k);
      }
      const size_t tries = std::min<size_t>(near.size(), 24);
      std::partial_sort(near.begin(), near.begin() + tries, near.end());
      for (size_t k = 0; k < tries && !moved[j]; ++k) {
        if (near[k].first > 0.1 * g.height) break;
        const Vec3 x = s.P.row(near[k].second).transpose();
        if (winding_number(V, F, x) > 0.5) pos[j] = x, moved[j] = true;
      }
    }

    EmbedResult out;
    out.cost = e.cost;
    out.cost_per_bone = e.cost / std::max<size_t>(1, r.bones.size());
    std::vector<int> new_index(t.size(), -1);
    for (int j = 0; j < t.size(); ++j) {
      if (!placed[j]) {
        out.dropped.push_back(t.joints[j].name);
        continue;
      }
      Joint jt;
      jt.name = t.joints[j].name;
      jt.label = t.joints[j].label;
      jt.parent = t.joints[j].parent < 0 ? -1 : new_index[t.joints[j].parent];
      jt.rest.t = jt.parent < 0 ? pos[j] : Vec3(pos[j] - pos[t.joints[j].parent]);
      new_index[j] = out.skeleton.size();
      out.skeleton.joints.push_back(jt);

      JointReport rep;
      rep.name = jt.name;
      rep.label = jt.label;
      rep.position = pos[j];
      rep.reduced = reduced_flag[j];
      rep.moved_inside = moved[j];
      out.joints.push_back(rep);
    }
    rebind_to_rest(out.skeleton);

    // Report: inside or not, and how far from the candidate curve and the surface.
    for (JointReport& rep : out.joints) {
      if (!opts.report) break;
      rep.winding_number = winding_number(V, F, rep.position);
      rep.inside = rep.winding_number > 0.5;
      rep.distance_to_surface = surface->distance(rep.position);
      double dm = kInf;
      for (int k = 0; k < cs.E.rows(); ++k)
        dm = std::min(dm, point_segment_distance(rep.position, cs.P.row(cs.E(k, 0)).transpose(),
                                           cs.P.row(cs.E(k, 1)).transpose()));
      if (cs.E.rows() == 0)
        for (int k = 0; k < cs.num_nodes(); ++k) dm = std::min(dm, (rep.position - cs.P.row(k).transpose()).norm());
      rep.distance_to_medial = dm;
    }
    return out;
  });
}

Result<EmbedResult> embed_skeleton(const MatrixX3d& V, const MatrixX3i& F, const SkeletonTemplate& t,
                                   const EmbedOptions& opts) {
  // The flow's result varies a little with its edge-collapse order (CGAL orders a set of edges by
  // address), and on hard shapes (the elephant's trunk and tail loops) a variant can lose a limb.
  // A poor fit is therefore retried on skeletons contracted with other collapse lengths, keeping
  // the cheapest embedding.
  static const double factors[] = {1.0, 1.5, 0.7};
  Result<EmbedResult> best = bad_input("", "no curve skeleton");
  for (int a = 0; a < std::clamp(opts.attempts, 1, 3); ++a) {
    CurveSkeletonOptions so = opts.skeleton;
    so.min_edge_length_factor *= factors[a];
    Result<CurveSkeleton> cs = curve_skeleton(V, F, so);
    if (!cs) return cs.error();
    Result<EmbedResult> r = embed_skeleton(V, F, *cs, t, opts);
    if (r && (!best || r->cost < best->cost)) best = std::move(r);
    else if (!r && a == 0) best = std::move(r);
    if (best && best->cost_per_bone <= opts.retry_cost_per_bone) break;
  }
  return best;
}

}  // namespace chimera
