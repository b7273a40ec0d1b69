// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Off-screen thumbnails of suggestions (OSMesa, Mesa's software GL), encoded as PNG (libpng).
#include <cstdint>
#include <vector>

#include "chimera/core/model.hpp"
#include "chimera/core/status.hpp"

namespace chimera {

struct ThumbnailOptions {
  int width = 256, height = 256;
  // Fixed camera from the canonical frame: the character faces +Z, the camera looks at it from
  // the front, turned this far towards its left (+X) and raised this far, so both a face and a
  // side (and left/right symmetry, or its absence) show. Orthographic, fitted to the bounds.
  double yaw_deg = 35.0, pitch_deg = 20.0;
  std::uint8_t background[3] = {245, 245, 245};
};

// Flat Lambert shading (one normal per face, a head light and a fill light), each part in its own
// colour (by label family, so pairs share a colour). Returns RGB rows, top row first (#h by #w
// by 3 bytes). Errors (Internal): no OSMesa context.
Result<std::vector<std::uint8_t>> render_rgb(const RiggedModel& m, const ThumbnailOptions& opts = {});

// 8-bit RGB PNG of the pixels (top row first). Errors (Internal): libpng failed.
Result<std::vector<std::uint8_t>> encode_png(const std::vector<std::uint8_t>& rgb, int width, int height);

// render_rgb then encode_png.
Result<std::vector<std::uint8_t>> render_thumbnail(const RiggedModel& m, const ThumbnailOptions& opts = {});

}  // namespace chimera
