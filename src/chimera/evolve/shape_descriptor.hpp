// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The shape descriptor behind the diversity of a suggestion set (Xu et al. 2012 use a descriptor
// distance for diversity; see docs/EVOLVE.md for the choice): the part composition (how many
// parts of each label family) and the D2 shape distribution of Osada et al. 2002.
#include <array>
#include <cstdint>
#include <vector>

#include "chimera/core/mesh.hpp"
#include "chimera/core/model.hpp"

namespace chimera {

// Label families counted by the composition, in this order; everything else counts as "other".
inline constexpr std::array<const char*, 11> kCompositionFamilies = {
    "hips", "torso", "neck", "head", "tail", "arm", "leg", "foreleg", "hindleg", "wing", "other"};

struct DescriptorOptions {
  int pairs = 16384;  // D2 point pairs; ours: the histogram's L1 sampling noise is ~0.02 at 16k
  int bins = 64;
  std::uint64_t seed = 1;  // the same for every shape, so equal shapes give equal histograms
  // Distance weights (docs/EVOLVE.md): both terms lie in [0, 1].
  double composition_weight = 0.5;
  double d2_weight = 0.5;
};

struct ShapeDescriptor {
  std::vector<double> composition;  // counts per kCompositionFamilies entry
  std::vector<double> d2;           // #bins, sums to 1
};

// Osada's D2: distances between `pairs` pairs of points drawn uniformly (by area) on the surface
// with a seeded std::mt19937_64, divided by the bounding-box diagonal, histogrammed into `bins`
// bins over [0, 1] and normalized to sum 1. Empty mesh: all zeros.
std::vector<double> d2_distribution(const MatrixX3d& V, const MatrixX3i& F, int pairs, int bins, std::uint64_t seed);

// Part counts per family (kCompositionFamilies).
std::vector<double> part_composition(const Metadata& meta);

ShapeDescriptor shape_descriptor(const RiggedModel& m, const DescriptorOptions& opts = {});

// w_c * sum|ca - cb| / sum(ca + cb) + w_g * (1/2) sum|ha - hb|: 0 for identical descriptors,
// symmetric, at most w_c + w_g.
double descriptor_distance(const ShapeDescriptor& a, const ShapeDescriptor& b, const DescriptorOptions& opts = {});

}  // namespace chimera
