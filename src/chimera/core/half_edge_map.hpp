// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Half-edge (a, b) -> int, an open-addressing hash map with linear probing and backward-shift
// deletion (Knuth, TAOCP vol. 3, 6.4, Algorithm R): a local remesher looks half-edges up
// millions of times on a large seam, where std::unordered_map's node chasing dominated its time.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace chimera {

// The key of the directed edge a -> b (vertex indices >= 0).
inline std::uint64_t half_edge(int a, int b) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
}

class HalfEdgeMap {
 public:
  int* find(std::uint64_t key) {
    for (std::size_t i = slot(key);; i = (i + 1) & mask_) {
      if (keys_[i] == kEmpty) return nullptr;
      if (keys_[i] == key) return &values_[i];
    }
  }
  const int* find(std::uint64_t key) const { return const_cast<HalfEdgeMap*>(this)->find(key); }
  bool count(std::uint64_t key) const { return find(key) != nullptr; }
  int at(std::uint64_t key) const { return *find(key); }  // callers test interior() first
  int& operator[](std::uint64_t key) {
    if (2 * (size_ + 1) > keys_.size()) grow();
    std::size_t i = slot(key);
    for (; keys_[i] != kEmpty; i = (i + 1) & mask_)
      if (keys_[i] == key) return values_[i];
    keys_[i] = key;
    ++size_;
    return values_[i] = 0;
  }
  // Backward-shift deletion keeps probe chains intact without tombstones.
  void erase(std::uint64_t key) {
    std::size_t i = slot(key);
    while (keys_[i] != key) {
      if (keys_[i] == kEmpty) return;
      i = (i + 1) & mask_;
    }
    for (std::size_t j = (i + 1) & mask_; keys_[j] != kEmpty; j = (j + 1) & mask_) {
      const std::size_t home = slot(keys_[j]);
      if (((j - home) & mask_) >= ((j - i) & mask_)) {
        keys_[i] = keys_[j];
        values_[i] = values_[j];
        i = j;
      }
    }
    keys_[i] = kEmpty;
    --size_;
  }
  template <class Fn>
  void for_each(Fn fn) const {
    for (std::size_t i = 0; i < keys_.size(); ++i)
      if (keys_[i] != kEmpty) fn(keys_[i], values_[i]);
  }

 private:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};  // no vertex pair maps to it
  std::size_t slot(std::uint64_t key) const { return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> 20) & mask_; }
  void grow() {
    std::vector<std::uint64_t> keys = std::move(keys_);
    std::vector<int> values = std::move(values_);
    const std::size_t cap = std::max<std::size_t>(64, 2 * keys.size());
    keys_.assign(cap, kEmpty);
    values_.assign(cap, 0);
    mask_ = cap - 1;
    size_ = 0;
    for (std::size_t i = 0; i < keys.size(); ++i)
      if (keys[i] != kEmpty) (*this)[keys[i]] = values[i];
  }
  std::vector<std::uint64_t> keys_;
  std::vector<int> values_;
  std::size_t mask_ = 0, size_ = 0;
};

}  // namespace chimera
