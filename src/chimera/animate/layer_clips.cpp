// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/animate/layer_clips.hpp"

#include <set>

namespace chimera {

Clip layer_clips(const Clip& base, const std::vector<Clip>& layers) {
  Clip out = base;
  std::set<int> taken;
  for (const auto& ch : base.channels) taken.insert(ch.joint);
  for (const Clip& l : layers)
    for (const auto& ch : l.channels)
      if (taken.insert(ch.joint).second) out.channels.push_back(ch);
  return out;
}

}  // namespace chimera
