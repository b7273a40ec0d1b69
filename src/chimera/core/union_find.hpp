// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Disjoint sets of the integers 0..n-1 (union-find).
// Source: R. E. Tarjan, "Efficiency of a Good But Not Linear Set Union Algorithm", JACM 22(2), 1975;
// find compresses by path halving (Tarjan and van Leeuwen 1984). Union is by the order of the
// arguments (a's root is put under b's), not by rank, so that which element ends up a root is
// determined by the calls alone: callers rely on it for reproducible component numbering.
#include <numeric>
#include <vector>

namespace chimera {

class UnionFind {
 public:
  explicit UnionFind(int n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
  // The representative of x's set. Precondition: 0 <= x < size().
  int find(int x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  // Merges the sets of a and b; the representative of the result is b's.
  void unite(int a, int b) { parent_[find(a)] = find(b); }
  int size() const { return static_cast<int>(parent_.size()); }

 private:
  std::vector<int> parent_;
};

}  // namespace chimera
