// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Carrying source motion over to a merged creature: the main body plays its own clip and every
// attached part plays the motion its joints had in their source model (RiggedModel::source_clips,
// kept by merge), retimed to one common duration and phase.
#include <map>
#include <string>
#include <vector>

#include "chimera/core/animation.hpp"
#include "chimera/core/model.hpp"
#include "chimera/core/status.hpp"

namespace chimera {

struct CarryOptions {
  std::string main_clip;  // main's clip; empty: its first with "walk" in the name, else its first
                          // (no clip at all: the sources set the duration)
  // Per source model: its clip to play. Default: the clip named like the main clip (ignoring
  // case), else one sharing a gait word with it (walk, run, ...), else its first.
  std::map<std::string, std::string> source_clip;
  // Per source model: phase offset, in cycles, added to its retimed clock (0: both start together).
  std::map<std::string, double> phase;
  double fps = 30.0;
  std::string name = "carried";
};

struct CarriedSource {
  std::string source, clip;
  double source_duration = 0.0;
  double time_scale = 1.0;  // source seconds per output second
  double phase = 0.0;
  int joints = 0;           // joints it animates
};

struct CarryResult {
  Clip clip;              // one clip over every joint any of them animates
  std::string main_clip;  // empty when main had none
  double duration = 0.0;
  std::vector<CarriedSource> sources;
};

// Duration T: the main clip's, else the longest source clip's. A source clip of duration D plays
// at t_src = frac(t / T + phase) * D, so each completes one cycle in T (a looping gait stays a loop).
// Main's joints without a source channel keep the main clip's motion unchanged. Errors (BadInput):
// a main_clip or source clip name that does not exist, nothing to carry (no clip and no source).
Result<CarryResult> carry_clips(const RiggedModel& m, const CarryOptions& opts = {});

// Fraction of the clip's cycle at which the joint (a foot) is lowest in model space: the contact
// phase used to compare the timing of two sources' gaits.
double foot_contact_phase(const RiggedModel& m, const Clip& clip, int joint, int samples = 240);

}  // namespace chimera
