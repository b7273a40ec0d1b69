// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// A procedural tail sway: a travelling wave down the tail chain, side to side about the up axis.
#include "chimera/core/animation.hpp"
#include "chimera/core/model.hpp"
#include "chimera/core/status.hpp"

namespace chimera {

struct TailSwayOptions {
  double period = 1.2;          // s; ours, a relaxed swish
  double amplitude_deg = 12;    // per joint, so a long tail swings further at its tip
  double lag = 0.12;            // of the cycle per joint down the chain: the wave travels tipwards
  double fps = 30.0;
  int cycles = 1;
  std::string name = "tail_sway";
};

// The tail chains (label "tail"). Errors (BadInput): no tail.
Result<Clip> tail_sway(const RiggedModel& m, const TailSwayOptions& opts = {});

}  // namespace chimera
