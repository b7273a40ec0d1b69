// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/rig/reduce_template.hpp"

#include <algorithm>
#include <cmath>

namespace chimera {

ReducedSkeleton reduce_template(const SkeletonTemplate& t) {
  ReducedSkeleton r;
  std::vector<int> to_reduced(t.size(), -1);
  for (int j = 0; j < t.size(); ++j) {
    const bool keep = t.joints[j].parent < 0 || t.children(j).size() != 1;
    if (keep) {
      to_reduced[j] = static_cast<int>(r.joints.size());
      r.joints.push_back(j);
    }
  }
  r.bone_to.assign(r.joints.size(), -1);
  for (int rj = 1; rj < static_cast<int>(r.joints.size()); ++rj) {
    ReducedBone b;
    b.child = rj;
    int j = r.joints[rj];
    std::vector<int> chain{j};
    int p = t.joints[j].parent;
    while (to_reduced[p] < 0) chain.push_back(p), p = t.joints[p].parent;
    std::reverse(chain.begin(), chain.end());
    b.parent = to_reduced[p];
    b.chain = chain;
    int prev = p;
    for (int c : chain) {
      b.length += (t.joints[c].position - t.joints[prev].position).norm();
      b.optional = b.optional || t.joints[c].optional;
      prev = c;
    }
    const Eigen::Vector3d d = t.joints[j].position - t.joints[p].position;
    b.direction = d.normalized();
    b.tolerance = t.joints[j].tolerance_deg * M_PI / 180.0;
    r.bone_to[rj] = static_cast<int>(r.bones.size());
    r.bones.push_back(b);
  }
  r.mirror.resize(r.joints.size());
  for (int rj = 0; rj < static_cast<int>(r.joints.size()); ++rj)
    r.mirror[rj] = to_reduced[t.joints[r.joints[rj]].mirror];
  return r;
}

}  // namespace chimera
