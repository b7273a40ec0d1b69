// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <cstring>
#include <functional>

#include "chimera/core/status.hpp"
#include "chimera/io/gltf_accessor.hpp"
#include "chimera/io/gltf_container.hpp"
#include "chimera/io/gltf_material.hpp"

using namespace chimera;
using namespace chimera::io;

namespace {

void put32(std::vector<std::uint8_t>& b, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) b.push_back(static_cast<std::uint8_t>(v >> (8 * k)));
}

// A GLB of one JSON chunk (padded to 4 bytes with spaces), as the specification lays it out.
std::vector<std::uint8_t> glb(std::string json) {
  while (json.size() % 4) json += ' ';
  std::vector<std::uint8_t> b;
  put32(b, 0x46546C67);  // "glTF"
  put32(b, 2);
  put32(b, static_cast<std::uint32_t>(12 + 8 + json.size()));
  put32(b, static_cast<std::uint32_t>(json.size()));
  put32(b, 0x4E4F534A);  // "JSON"
  b.insert(b.end(), json.begin(), json.end());
  return b;
}

std::string thrown(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(GltfContainer, ChecksTheGlbHeaderAndReturnsTheJsonChunk) {
  const auto ok = glb(R"({"asset":{"version":"2.0"}})");
  EXPECT_EQ(check_glb_container(ok).substr(0, 27), R"({"asset":{"version":"2.0"}})");
  EXPECT_NE(thrown([] { check_glb_container(std::vector<std::uint8_t>(8, 0)); }).find("truncated glb"), std::string::npos);
  auto lying = ok;
  lying[8] += 40;  // the header claims more bytes than the file has
  EXPECT_FALSE(thrown([&] { check_glb_container(lying); }).empty());
  EXPECT_NE(thrown([] { precheck_json(R"({"extensionsRequired":["KHR_draco_mesh_compression"]})", "."); })
                .find("KHR_draco_mesh_compression"),
            std::string::npos);
  EXPECT_NE(thrown([] { precheck_json(R"({"buffers":[{"uri":"no%20such.bin","byteLength":4}]})", "."); })
                .find("missing external buffer 'no%20such.bin'"),
            std::string::npos);
}

TEST(GltfAccessor, NormalizedIntegersMapAsTheSpecificationSays) {
  tinygltf::Model g;
  g.buffers.resize(1);
  g.buffers[0].data = {0, 255, 51, 128};
  g.bufferViews.resize(1);
  g.bufferViews[0].buffer = 0;
  g.bufferViews[0].byteLength = 4;
  tinygltf::Accessor a;
  a.bufferView = 0;
  a.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
  a.type = TINYGLTF_TYPE_SCALAR;
  a.count = 4;
  a.normalized = true;
  g.accessors.push_back(a);
  const Decoded d = read_accessor(g, 0, "test");
  ASSERT_EQ(d.count, 4);
  EXPECT_EQ(d.comps, 1);
  EXPECT_DOUBLE_EQ(d(0, 0), 0.0);
  EXPECT_DOUBLE_EQ(d(1, 0), 1.0);
  EXPECT_DOUBLE_EQ(d(2, 0), 0.2);
  EXPECT_DOUBLE_EQ(d(3, 0), 128.0 / 255.0);
  // One element too many runs past the view: an error naming the accessor, no read.
  g.accessors[0].count = 5;
  EXPECT_NE(thrown([&] { read_accessor(g, 0, "test"); }).find("accessor 0 (test)"), std::string::npos);
  EXPECT_NE(thrown([&] { read_accessor(g, 3, "weights"); }).find("refers to accessor 3"), std::string::npos);
}

TEST(GltfMaterial, FactorsAndTextureImageAreKeptAndBadIndicesNamed) {
  tinygltf::Model g;
  g.images.resize(1);
  g.textures.resize(1);
  g.textures[0].source = 0;
  tinygltf::Material gm;
  gm.name = "skin";
  gm.pbrMetallicRoughness.baseColorFactor = {0.5, 0.25, 1.0, 1.0};
  gm.pbrMetallicRoughness.metallicFactor = 0.0;
  gm.pbrMetallicRoughness.roughnessFactor = 0.7;
  gm.pbrMetallicRoughness.baseColorTexture.index = 0;
  const Material m = convert_material(g, gm, 0);
  EXPECT_EQ(m.name, "skin");
  EXPECT_EQ(m.base_color, Eigen::Vector4d(0.5, 0.25, 1.0, 1.0));
  EXPECT_DOUBLE_EQ(m.roughness, 0.7);
  EXPECT_EQ(m.base_color_image, 0);
  gm.pbrMetallicRoughness.baseColorTexture.index = 3;
  EXPECT_NE(thrown([&] { convert_material(g, gm, 2); }).find("material 2 refers to texture 3"), std::string::npos);
  // An image without data is an error naming it; PNG bytes are typed by their signature.
  EXPECT_NE(thrown([&] { convert_image(g, g.images[0], 0); }).find("image 0 has no data"), std::string::npos);
  g.images[0].image = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n', 0, 0};
  EXPECT_EQ(convert_image(g, g.images[0], 0).mime_type, "image/png");
}
