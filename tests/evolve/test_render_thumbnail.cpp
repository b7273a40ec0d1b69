// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include "../shared/capsule_characters.hpp"
#include "chimera/evolve/render_thumbnail.hpp"

using namespace chimera;
using Vec3 = Eigen::Vector3d;

TEST(RenderThumbnail, DrawsTheShapeInTheMiddle) {
  RiggedModel m;
  m.mesh = test_shapes::mesh_capsules({{Vec3(0, 0.2, 0), Vec3(0, 1.8, 0), 0.2, ""}}, 0.05);
  ThumbnailOptions o;
  o.width = 64;
  o.height = 96;
  auto rgb = render_rgb(m, o);
  ASSERT_TRUE(rgb.ok()) << rgb.error().what();
  ASSERT_EQ(rgb->size(), 64u * 96 * 3);
  auto px = [&](int x, int y) { return &(*rgb)[(static_cast<size_t>(y) * 64 + x) * 3]; };
  auto is_bg = [&](int x, int y) {
    const auto* p = px(x, y);
    return p[0] == o.background[0] && p[1] == o.background[1] && p[2] == o.background[2];
  };
  EXPECT_FALSE(is_bg(32, 48));  // a vertical capsule fills the centre
  EXPECT_TRUE(is_bg(1, 48));    // but not the sides
  EXPECT_TRUE(is_bg(62, 48));
  // Lambert shading: not one flat colour.
  std::set<int> shades;
  for (int y = 10; y < 86; ++y) shades.insert(px(32, y)[0]);
  EXPECT_GT(shades.size(), 3u);
}

TEST(RenderThumbnail, PngIsDeterministic) {
  RiggedModel m;
  m.mesh = test_shapes::mesh_capsules({{Vec3(0, 0, 0), Vec3(0.5, 0.5, 0), 0.2, ""}}, 0.05);
  auto a = render_thumbnail(m), b = render_thumbnail(m);
  ASSERT_TRUE(a.ok()) << a.error().what();
  ASSERT_TRUE(b.ok());
  ASSERT_GT(a->size(), 8u);
  const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  EXPECT_TRUE(std::equal(sig, sig + 8, a->begin()));
  EXPECT_EQ(*a, *b);
  EXPECT_FALSE(encode_png(std::vector<std::uint8_t>(10), 4, 4).ok());
}
