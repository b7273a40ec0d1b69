// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/animate/limb_chains.hpp"

#include <algorithm>
#include <functional>

namespace chimera {

std::string limb_family(const std::string& label) {
  const auto dot = label.find('.');
  return dot == std::string::npos ? label : label.substr(0, dot);
}

int limb_side(const std::string& label) {
  const auto dot = label.find('.');
  if (dot == std::string::npos) return 0;
  const std::string sfx = label.substr(dot + 1, 1);
  return sfx == "L" ? 1 : sfx == "R" ? -1 : 0;
}

const std::vector<std::string>& leg_families() {
  static const std::vector<std::string> f{"leg", "foreleg", "hindleg"};
  return f;
}

std::vector<LimbChain> limb_chains(const Skeleton& s, const std::vector<std::string>& families) {
  const int n = s.size();
  std::vector<std::vector<int>> kids(n);
  for (int j = 0; j < n; ++j)
    if (s.joints[j].parent >= 0) kids[s.joints[j].parent].push_back(j);
  // Same-label descendants reachable through same-label joints; children follow parents, so a
  // reverse pass sees every child first.
  std::vector<int> depth(n, 0);
  for (int j = n - 1; j >= 0; --j)
    for (int c : kids[j])
      if (s.joints[c].label == s.joints[j].label) depth[j] = std::max(depth[j], depth[c] + 1);
  std::vector<LimbChain> out;
  for (int j = 0; j < n; ++j) {
    const std::string& label = s.joints[j].label;
    if (label.empty()) continue;
    const std::string fam = limb_family(label);
    if (std::find(families.begin(), families.end(), fam) == families.end()) continue;
    const int p = s.joints[j].parent;
    if (p >= 0 && s.joints[p].label == label) continue;
    LimbChain c{label, fam, limb_side(label), {j}};
    for (int k = j;;) {
      int next = -1;
      for (int ch : kids[k])
        if (s.joints[ch].label == label && (next < 0 || depth[ch] > depth[next])) next = ch;
      if (next < 0) break;
      c.joints.push_back(next);
      k = next;
    }
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace chimera
