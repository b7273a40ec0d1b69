// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Layering procedural clips: a gait with the tail swaying and the wings beating on top.
#include <vector>

#include "chimera/core/animation.hpp"

namespace chimera {

// base with the channels of each layer on joints base does not animate (base wins), the layers'
// keys kept as they are (a shorter layer holds its last key; glTF players do the same).
Clip layer_clips(const Clip& base, const std::vector<Clip>& layers);

}  // namespace chimera
