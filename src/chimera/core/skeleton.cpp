// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/core/skeleton.hpp"

#include <Eigen/LU>
#include <functional>
#include <set>

namespace chimera {

int Skeleton::find(const std::string& name) const {
  for (int i = 0; i < size(); ++i)
    if (joints[i].name == name) return i;
  return -1;
}

std::vector<int> Skeleton::children(int j) const {
  std::vector<int> out;
  for (int i = 0; i < size(); ++i)
    if (joints[i].parent == j) out.push_back(i);
  return out;
}

std::vector<int> Skeleton::roots() const { return children(-1); }

std::vector<Eigen::Matrix4d> global_transforms(const Skeleton& s, const std::vector<Trs>& local) {
  std::vector<Eigen::Matrix4d> g(s.size());
  for (int i = 0; i < s.size(); ++i) {
    const Eigen::Matrix4d l = local[i].matrix();
    const int p = s.joints[i].parent;
    g[i] = p < 0 ? l : Eigen::Matrix4d(g[p] * l);
  }
  return g;
}

std::vector<Trs> rest_pose(const Skeleton& s) {
  std::vector<Trs> out;
  out.reserve(s.size());
  for (const auto& j : s.joints) out.push_back(j.rest);
  return out;
}

std::vector<Eigen::Matrix4d> rest_global_transforms(const Skeleton& s) {
  return global_transforms(s, rest_pose(s));
}

void rebind_to_rest(Skeleton& s) {
  const auto g = rest_global_transforms(s);
  for (int i = 0; i < s.size(); ++i) s.joints[i].inverse_bind = g[i].inverse();
}

std::string validate_skeleton(const Skeleton& s) {
  std::set<std::string> names;
  for (int i = 0; i < s.size(); ++i) {
    const Joint& j = s.joints[i];
    if (j.parent >= i || j.parent < -1) return "joint '" + j.name + "' has a parent that does not precede it";
    if (!names.insert(j.name).second) return "duplicate joint name '" + j.name + "'";
    if (!j.rest.t.allFinite() || !j.rest.r.coeffs().allFinite() || !j.rest.s.allFinite() ||
        !j.inverse_bind.allFinite())
      return "joint '" + j.name + "' has a non-finite transform";
  }
  return "";
}

std::vector<int> sort_topologically(Skeleton& s) {
  const int n = s.size();
  std::vector<std::vector<int>> kids(n);
  std::vector<int> roots;
  for (int i = 0; i < n; ++i) {
    const int p = s.joints[i].parent;
    (p < 0 || p >= n ? roots : kids[p]).push_back(i);
  }
  std::vector<int> order;
  order.reserve(n);
  std::function<void(int)> visit = [&](int j) {
    order.push_back(j);
    for (int c : kids[j]) visit(c);
  };
  for (int r : roots) visit(r);
  std::vector<int> old_to_new(n, -1);
  for (int k = 0; k < static_cast<int>(order.size()); ++k) old_to_new[order[k]] = k;
  std::vector<Joint> out;
  out.reserve(order.size());
  for (int old : order) {
    Joint j = s.joints[old];
    j.parent = (j.parent < 0 || j.parent >= n) ? -1 : old_to_new[j.parent];
    out.push_back(std::move(j));
  }
  s.joints = std::move(out);
  return old_to_new;
}

}  // namespace chimera
