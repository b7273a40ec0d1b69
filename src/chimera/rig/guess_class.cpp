// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/rig/guess_class.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

namespace chimera {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Geodesic distances over the live (unpruned) nodes of the medial graph from `src`, with
// predecessors.
std::vector<double> geodesic(const MedialGraph& g, int src, std::vector<int>& pred) {
  std::vector<double> d(g.num_nodes(), kInf);
  pred.assign(g.num_nodes(), -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> q;
  d[src] = 0.0;
  q.emplace(0.0, src);
  while (!q.empty()) {
    auto [di, i] = q.top();
    q.pop();
    if (di > d[i]) continue;
    for (int j : g.adj[i]) {
      if (g.pruned[j]) continue;
      const double nd = di + (g.P.row(i) - g.P.row(j)).norm();
      if (nd < d[j]) d[j] = nd, pred[j] = i, q.emplace(nd, j);
    }
  }
  return d;
}

struct Topology {
  std::vector<int> feet;  // one end node per ground contact, lowest first
  double lean_deg = 0.0;
};

// Ground contacts: live graph ends near the floor, those joined by a short path counted once
// (toes, claws); for two contacts, the lean of the upper body: the centroid of the nodes above
// the pelvis (the highest point of the path between the feet) seen from the pelvis.
Topology topology(const MedialGraph& g, const GuessClassOptions& o) {
  Topology t;
  const double ymin = g.P.col(1).minCoeff();
  std::vector<int> ends;
  for (int i = 0; i < g.num_nodes(); ++i) {
    if (g.pruned[i]) continue;
    int d = 0;
    for (int j : g.adj[i]) d += g.pruned[j] ? 0 : 1;
    if (d == 1 && g.P(i, 1) - ymin < o.ground * g.height) ends.push_back(i);
  }
  std::sort(ends.begin(), ends.end(), [&](int a, int b) { return g.P(a, 1) < g.P(b, 1); });
  std::vector<int> pred;
  for (int e : ends) {
    const std::vector<double> d = geodesic(g, e, pred);
    bool separate = true;
    for (int f : t.feet) separate = separate && d[f] > o.same_foot * g.height;
    if (separate) t.feet.push_back(e);
  }
  if (t.feet.size() == 2) {
    const std::vector<double> d = geodesic(g, t.feet[0], pred);
    if (std::isfinite(d[t.feet[1]])) {
      int pelvis = t.feet[1];
      for (int k = t.feet[1]; k >= 0; k = pred[k])
        if (g.P(k, 1) > g.P(pelvis, 1)) pelvis = k;
      Eigen::RowVector3d c = Eigen::RowVector3d::Zero();
      int n = 0;
      for (int i = 0; i < g.num_nodes(); ++i)
        if (!g.pruned[i] && g.P(i, 1) > g.P(pelvis, 1)) c += g.P.row(i), ++n;
      if (n > 0) {
        const Eigen::RowVector3d v = c / n - g.P.row(pelvis);
        t.lean_deg = std::atan2(std::abs(v.z()), std::max(v.y(), 1e-12)) * 180.0 / M_PI;
      }
    }
  }
  return t;
}

}  // namespace

Result<ClassGuess> guess_class(const MatrixX3d& V, const MatrixX3i& F, const CurveSkeleton& cs,
                               const GuessClassOptions& opts) {
  if (cs.num_nodes() < 2) return bad_input("", "curve skeleton has fewer than 2 nodes");
  const MedialGraph g = medial_graph(V, F, cs, opts.embed.graph);
  const Topology topo = topology(g, opts);
  ClassGuess out;
  out.feet = static_cast<int>(topo.feet.size());
  out.lean_deg = topo.lean_deg;

  EmbedOptions eo = opts.embed;
  eo.report = false;
  const CharacterClass classes[3] = {CharacterClass::Humanoid, CharacterClass::Quadruped, CharacterClass::Bird};
  const int template_feet[3] = {2, 4, 2};
  for (int c = 0; c < 3; ++c) {
    Result<EmbedResult> r = embed_skeleton(V, F, cs, skeleton_template(classes[c]), eo);
    double s = r ? r->cost : 1e3;
    if (out.feet != template_feet[c]) s += opts.feet_mismatch;
    // Bipeds: an upright upper body is a humanoid's, a forward-leaning one a bird's.
    if (out.feet == 2 && c != 1) {
      const double excess = (topo.lean_deg - opts.lean_biped) / 45.0;
      s += opts.lean_weight * (c == 0 ? std::max(0.0, excess) : std::max(0.0, -excess));
    }
    out.score[c] = s;
  }
  const int best = static_cast<int>(std::min_element(out.score, out.score + 3) - out.score);
  double z = 0.0;
  for (double s : out.score) z += std::exp(-(s - out.score[best]) / opts.temperature);
  out.character_class = classes[best];
  out.confidence = 1.0 / z;
  out.reason = std::to_string(out.feet) + " feet, upper body lean " +
               std::to_string(static_cast<int>(std::lround(out.lean_deg))) + " deg, " +
               to_string(classes[best]) + " template fits best";
  return out;
}

Result<ClassGuess> guess_class(const MatrixX3d& V, const MatrixX3i& F, const GuessClassOptions& opts) {
  Result<CurveSkeleton> cs = curve_skeleton(V, F, opts.embed.skeleton);
  if (!cs) return cs.error();
  return guess_class(V, F, *cs, opts);
}

}  // namespace chimera
