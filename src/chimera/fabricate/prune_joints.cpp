// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/fabricate/prune_joints.hpp"

#include <algorithm>
#include <cstdio>
#include <numeric>

namespace chimera {

namespace {
std::string fmt(const char* f, double a, double b = 0, double c = 0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}
}  // namespace

std::vector<JointDecision> prune_joints(const Skeleton& s, const std::vector<JointFacts>& facts,
                                        const PruneOptions& o) {
  const int n = s.size();
  std::vector<JointDecision> d(n);
  std::vector<int> state(n, 0);  // 0 undecided, 1 kept, -1 removed
  auto set = [&](int j, int st, const std::string& why) {
    for (int k : {j, facts[j].mirror}) {
      if (k < 0 || state[k] != 0) continue;
      state[k] = st;
      d[k].keep = st > 0;
      d[k].reason = k == j ? why : why + " (with its mirror " + s.joints[j].name + ")";
    }
  };
  for (int j = 0; j < n; ++j)
    if (s.joints[j].parent < 0) set(j, 1, "root: carries the torso piece");
  for (int j = 0; j < n; ++j)
    if (facts[j].user) set(j, 1, "named by the user");
  // Each critical joint with its own part's reason first (a mirror pair is usually critical on
  // both sides), then their mirrors that are not.
  for (int j = 0; j < n; ++j)
    if (facts[j].critical && state[j] == 0) {
      state[j] = 1;
      d[j].keep = true;
      d[j].reason = "critical: boundary of part " + facts[j].part;
    }
  for (int j = 0; j < n; ++j)
    if (facts[j].critical) set(facts[j].mirror < 0 ? j : facts[j].mirror, 1, "critical: mirror of " + s.joints[j].name + ", boundary of part " + facts[j].part);
  auto pair_rho = [&](int j) {
    const int m = facts[j].mirror;
    return m >= 0 ? std::max(facts[j].rho, facts[m].rho) : facts[j].rho;
  };
  auto pair_area = [&](int j) {
    const int m = facts[j].mirror;
    return m >= 0 ? std::min(facts[j].section_area, facts[m].section_area) : facts[j].section_area;
  };
  for (int j = 0; j < n; ++j)
    if (state[j] == 0 && pair_area(j) < o.min_area)
      set(j, -1, fmt("rule 3: cross-section %.1f below A_min %.1f", pair_area(j), o.min_area));
  for (int j = 0; j < n; ++j) {
    const double limit = o.static_rho_per_pose * std::max(1, facts[j].poses);
    if (state[j] == 0 && pair_rho(j) < limit) set(j, -1, fmt("rule 2: static, rho %.4f below %.4f", pair_rho(j), limit));
  }
  // Rule 1 against the nearest neighbours that are not removed: the kept-or-undecided ancestor and
  // children (through removed joints, which no longer separate anything).
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return pair_rho(a) < pair_rho(b); });
  auto live_parent = [&](int j) {
    int p = s.joints[j].parent;
    while (p >= 0 && state[p] < 0) p = s.joints[p].parent;
    return p;
  };
  for (int j : order) {
    if (state[j] != 0) continue;
    std::vector<int> nb;
    if (int p = live_parent(j); p >= 0) nb.push_back(p);
    for (int k = 0; k < n; ++k)
      if (k != j && state[k] >= 0 && live_parent(k) == j) nb.push_back(k);
    std::string why;
    for (int k : nb) {
      const double dij = (facts[j].sphere.centre - facts[k].sphere.centre).norm();
      const double lim = o.distance_factor * (facts[j].sphere.radius + facts[k].sphere.radius);
      if (dij < lim && pair_rho(j) < pair_rho(k)) {
        why = "rule 1: " + fmt("%.2f from ", dij) + s.joints[k].name + fmt(" (< %.2f) and moves less", lim);
        break;
      }
    }
    if (!why.empty())
      set(j, -1, why);
    else
      set(j, 1, fmt("moves (rho %.4f) with room for a mechanism (section %.1f)", pair_rho(j), pair_area(j)));
  }
  return d;
}

}  // namespace chimera
