// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/rig/guess_class.hpp"

#include <algorithm>
#include <cmath>

#include "chimera/core/shortest_paths.hpp"

namespace chimera {

namespace {

// Geodesic distances over the live (unpruned) nodes of the medial graph from `src`, with
// predecessors.
ShortestPaths geodesic(const MedialGraph& g, int src) {
  return shortest_paths(g.num_nodes(), {src}, [&](int i, auto&& visit) {
    for (int j : g.adj[i])
      if (!g.pruned[j]) visit(j, (g.P.row(i) - g.P.row(j)).norm());
  });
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
  for (int e : ends) {
    const std::vector<double> d = geodesic(g, e).distance;
    bool separate = true;
    for (int f : t.feet) separate = separate && d[f] > o.same_foot * g.height;
    if (separate) t.feet.push_back(e);
  }
  if (t.feet.size() == 2) {
    const ShortestPaths sp = geodesic(g, t.feet[0]);
    const std::vector<double>& d = sp.distance;
    const std::vector<int>& pred = sp.predecessor;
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

const CharacterClass kClasses[3] = {CharacterClass::Humanoid, CharacterClass::Quadruped, CharacterClass::Bird};

// Scores from the embedding penalties and the topology, then the class with the lowest score,
// its softmax probability and the one-line reason.
void finish(ClassGuess& out, const GuessClassOptions& opts) {
  const int template_feet[3] = {2, 4, 2};
  for (int c = 0; c < 3; ++c) {
    double s = out.embed_cost[c];
    if (out.feet != template_feet[c]) s += opts.feet_mismatch;
    // Bipeds: an upright upper body is a humanoid's, a forward-leaning one a bird's.
    if (out.feet == 2 && c != 1) {
      const double excess = (out.lean_deg - opts.lean_biped) / 45.0;
      s += opts.lean_weight * (c == 0 ? std::max(0.0, excess) : std::max(0.0, -excess));
    }
    out.score[c] = s;
  }
  const int best = static_cast<int>(std::min_element(out.score, out.score + 3) - out.score);
  double z = 0.0;
  for (double s : out.score) z += std::exp(-(s - out.score[best]) / opts.temperature);
  out.character_class = kClasses[best];
  out.confidence = 1.0 / z;
  out.reason = std::to_string(out.feet) + " feet, upper body lean " +
               std::to_string(static_cast<int>(std::lround(out.lean_deg))) + " deg, " +
               to_string(kClasses[best]) + " template fits best";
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
  for (int c = 0; c < 3; ++c) {
    Result<EmbedResult> r = embed_skeleton(V, F, cs, skeleton_template(kClasses[c]), eo);
    out.embed_cost[c] = r ? r->cost : 1e3;
    out.cost_per_bone[c] = r ? r->cost_per_bone : 1e3;
  }
  finish(out, opts);
  return out;
}

Result<ClassGuess> guess_class(const MatrixX3d& V, const MatrixX3i& F, const GuessClassOptions& opts) {
  static const double factors[] = {1.0, 1.5, 0.7};  // as embed_skeleton's retries
  Result<ClassGuess> best = bad_input("", "no curve skeleton");
  for (int a = 0; a < std::clamp(opts.embed.attempts, 1, 3); ++a) {
    CurveSkeletonOptions so = opts.embed.skeleton;
    so.min_edge_length_factor *= factors[a];
    Result<CurveSkeleton> cs = curve_skeleton(V, F, so);
    if (!cs) return cs.error();
    Result<ClassGuess> g = guess_class(V, F, *cs, opts);
    if (!g) return g;
    if (!best) {
      best = std::move(g);
    } else {
      // Each class keeps its best embedding. A skeleton variant can merge two feet into one but
      // hardly splits one foot into two ends far apart, so the most feet found are the evidence.
      for (int c = 0; c < 3; ++c)
        if (g->embed_cost[c] < best->embed_cost[c])
          best->embed_cost[c] = g->embed_cost[c], best->cost_per_bone[c] = g->cost_per_bone[c];
      if (g->feet > best->feet) best->feet = g->feet, best->lean_deg = g->lean_deg;
      finish(*best, opts);
    }
    const int w = static_cast<int>(best->character_class == CharacterClass::Humanoid ? 0
                                   : best->character_class == CharacterClass::Quadruped ? 1 : 2);
    if (best->confidence >= 0.9 && best->cost_per_bone[w] <= opts.embed.retry_cost_per_bone) break;
  }
  return best;
}

}  // namespace chimera
