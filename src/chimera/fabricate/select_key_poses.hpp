// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Which instants of a clip to print (the "key poses" of section 5.2). A print stands on a table,
// so of a walk cycle the frames with the feet planted are the ones worth printing: a mid-stride
// frame rests on one foot and no carving balances it.
#include <string>
#include <vector>

#include "chimera/core/animation.hpp"
#include "chimera/core/model.hpp"

namespace chimera {

struct KeyPoseOptions {
  int samples = 24;                 // instants of the clip that are scored
  double contact_fraction = 0.005;  // of the model's height: BalanceOptions' 0.8 mm at 160 mm
  double min_separation = 0.5;      // chosen instants at least this * duration / count apart
};

struct KeyPoseScore {
  double time = 0.0;     // s
  double margin = 0.0;   // of the skinned figure's centre of mass in its support (model units)
  double tilt_deg = 0.0; // how far it tips to rest
  bool rests = false;    // settles within SettleOptions::max_tilt_deg
};

// Scores `samples` instants of clip c: the skinned mesh (LBS) is posed, settled on the ground
// (settle_pose) and its volume's centre of mass measured against the convex hull of the contacts.
// Returns the scores in time order.
std::vector<KeyPoseScore> score_key_poses(const RiggedModel& m, const Clip& c, const KeyPoseOptions& o = {});

// `count` instants (sorted): greedily the best margin among those that rest, each at least
// min_separation * duration / count from those already chosen (cyclically); when too few rest or
// are far enough apart, the rest are filled evenly-spaced-first from the remaining instants.
std::vector<double> select_key_poses(const std::vector<KeyPoseScore>& scores, double duration, int count,
                                     const KeyPoseOptions& o = {});

}  // namespace chimera
