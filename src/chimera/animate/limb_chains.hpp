// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Limb chains found by label: the joints procedural motion drives (legs, wings, tails) and the
// chains retargeting maps a mocap skeleton onto.
#include <string>
#include <vector>

#include "chimera/core/skeleton.hpp"

namespace chimera {

struct LimbChain {
  std::string label;        // the label every joint of the chain carries ("leg.L", "tail", ...)
  std::string family;       // label without its side: "leg", "foreleg", "wing", "tail", ...
  int side = 0;             // +1 left (.L), -1 right (.R), 0 midline
  std::vector<int> joints;  // root first; each the parent of the next
};

// "hindleg.L" -> "hindleg", "tail" -> "tail".
std::string limb_family(const std::string& label);
// +1 for ".L", -1 for ".R", else 0.
int limb_side(const std::string& label);

// Chains of joints carrying one label of the given families: a chain starts at a joint whose
// parent carries a different label and continues through the child of the same label with the
// most such descendants. Several chains may share a label (a six-legged creature's second pair).
// Order: as the chain roots appear in the skeleton.
std::vector<LimbChain> limb_chains(const Skeleton& s, const std::vector<std::string>& families);

// The families that stand on the ground: leg, foreleg, hindleg.
const std::vector<std::string>& leg_families();

}  // namespace chimera
