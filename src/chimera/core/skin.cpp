// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/core/skin.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace chimera {

SkinWeights make_weights(int num_vertices, int num_joints,
                         const std::vector<std::vector<Influence>>& per_vertex) {
  std::vector<Eigen::Triplet<double>> trip;
  for (int v = 0; v < static_cast<int>(per_vertex.size()) && v < num_vertices; ++v)
    for (const auto& inf : per_vertex[v])
      if (inf.weight != 0.0) trip.emplace_back(v, inf.joint, inf.weight);
  SkinWeights w(num_vertices, num_joints);
  w.setFromTriplets(trip.begin(), trip.end());
  w.prune(0.0);
  w.makeCompressed();
  return w;
}

std::vector<int> normalize_weights(SkinWeights& w) {
  std::vector<int> empty_rows;
  for (int r = 0; r < w.outerSize(); ++r) {
    double sum = 0;
    for (SkinWeights::InnerIterator it(w, r); it; ++it) {
      if (!(it.value() > 0)) it.valueRef() = 0;  // also catches NaN
      sum += it.value();
    }
    if (sum <= 0) {
      empty_rows.push_back(r);
      continue;
    }
    for (SkinWeights::InnerIterator it(w, r); it; ++it) it.valueRef() /= sum;
  }
  w.prune(0.0);
  w.makeCompressed();
  return empty_rows;
}

std::vector<std::vector<Influence>> top_influences(const SkinWeights& w, int k) {
  std::vector<std::vector<Influence>> out(w.rows());
  for (int r = 0; r < w.outerSize(); ++r) {
    auto& row = out[r];
    for (SkinWeights::InnerIterator it(w, r); it; ++it)
      if (it.value() > 0) row.push_back({static_cast<int>(it.col()), it.value()});
    std::stable_sort(row.begin(), row.end(), [](const Influence& a, const Influence& b) {
      return a.weight > b.weight || (a.weight == b.weight && a.joint < b.joint);
    });
    if (static_cast<int>(row.size()) > k) {
      // Continuous cut: the (k+1)-th weight is taken off the k kept, so a joint that enters or
      // leaves a vertex's top k does so at weight 0, and the two vertices of an edge on which the
      // k-th and (k+1)-th weights cross follow the same joints (a plain cut switches one joint of
      // weight w_k for another there, and the edge tears in a pose).
      const double cut = row[k].weight;
      row.resize(k);
      double kept = 0;
      for (auto& i : row) kept += i.weight - cut;
      if (kept > 1e-9 * (kept + k * cut)) {
        for (auto& i : row) i.weight -= cut;
        row.erase(std::remove_if(row.begin(), row.end(), [](const Influence& i) { return i.weight <= 0; }), row.end());
      }
    }
    double sum = 0;
    for (auto& i : row) sum += i.weight;
    if (sum > 0)
      for (auto& i : row) i.weight /= sum;
  }
  return out;
}

int max_influences(const SkinWeights& w) {
  int best = 0;
  for (int r = 0; r < w.outerSize(); ++r) {
    int n = 0;
    for (SkinWeights::InnerIterator it(w, r); it; ++it) n += it.value() != 0.0;
    best = std::max(best, n);
  }
  return best;
}

std::string validate_weights(const SkinWeights& w, double tol) {
  for (int r = 0; r < w.outerSize(); ++r) {
    double sum = 0;
    for (SkinWeights::InnerIterator it(w, r); it; ++it) {
      if (!std::isfinite(it.value())) return "non-finite skin weight at vertex " + std::to_string(r);
      if (it.value() < 0) return "negative skin weight at vertex " + std::to_string(r);
      sum += it.value();
    }
    if (std::abs(sum - 1.0) > tol) {
      std::ostringstream s;
      s << "skin weights of vertex " << r << " sum to " << sum << ", not 1";
      return s.str();
    }
  }
  return "";
}

}  // namespace chimera
