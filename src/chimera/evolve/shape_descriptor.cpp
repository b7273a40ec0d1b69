// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/evolve/shape_descriptor.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "chimera/core/geometry.hpp"
#include "chimera/evolve/tool_checks.hpp"

namespace chimera {

namespace {
// A double in [0, 1) from the top 53 bits: the same on every standard library, unlike
// std::uniform_real_distribution, so histograms (and thus runs) agree across platforms.
double unit(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }
}  // namespace

std::vector<double> d2_distribution(const MatrixX3d& V, const MatrixX3i& F, int pairs, int bins, std::uint64_t seed) {
  std::vector<double> h(std::max(bins, 1), 0.0);
  if (F.rows() == 0 || pairs <= 0) return h;
  std::vector<double> cum(F.rows());
  double total = 0;
  for (int f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    total += 0.5 * (b - a).cross(c - a).norm();
    cum[f] = total;
  }
  const double diag = bounding_box(V).diagonal();
  if (total <= 0 || diag <= 0) return h;
  std::mt19937_64 rng(seed);
  auto sample = [&]() -> Eigen::Vector3d {
    const double t = unit(rng) * total;
    const int f = std::min<int>(static_cast<int>(std::upper_bound(cum.begin(), cum.end(), t) - cum.begin()),
                                static_cast<int>(F.rows()) - 1);
    double u = unit(rng), v = unit(rng);
    if (u + v > 1) {
      u = 1 - u;
      v = 1 - v;
    }
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    return a + u * (b - a) + v * (c - a);
  };
  for (int i = 0; i < pairs; ++i) {
    const Eigen::Vector3d p = sample(), q = sample();
    const double d = (p - q).norm() / diag;
    const int b = std::clamp(static_cast<int>(d * bins), 0, bins - 1);
    h[b] += 1.0;
  }
  for (double& x : h) x /= pairs;
  return h;
}

std::vector<double> part_composition(const Metadata& meta) {
  std::vector<double> c(kCompositionFamilies.size(), 0.0);
  for (const Part& p : meta.parts) {
    const std::string f = label_family(p.label);
    size_t k = kCompositionFamilies.size() - 1;
    for (size_t i = 0; i + 1 < kCompositionFamilies.size(); ++i)
      if (f == kCompositionFamilies[i]) k = i;
    c[k] += 1.0;
  }
  return c;
}

ShapeDescriptor shape_descriptor(const RiggedModel& m, const DescriptorOptions& opts) {
  return {part_composition(m.meta), d2_distribution(m.mesh.V, m.mesh.F, opts.pairs, opts.bins, opts.seed)};
}

double descriptor_distance(const ShapeDescriptor& a, const ShapeDescriptor& b, const DescriptorOptions& opts) {
  double diff = 0, sum = 0;
  for (size_t i = 0; i < std::min(a.composition.size(), b.composition.size()); ++i) {
    diff += std::abs(a.composition[i] - b.composition[i]);
    sum += a.composition[i] + b.composition[i];
  }
  const double dc = sum > 0 ? diff / sum : 0.0;
  double dg = 0;
  for (size_t i = 0; i < std::min(a.d2.size(), b.d2.size()); ++i) dg += std::abs(a.d2[i] - b.d2[i]);
  return opts.composition_weight * dc + opts.d2_weight * 0.5 * dg;
}

}  // namespace chimera
