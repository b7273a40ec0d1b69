// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/io/gltf_material.hpp"

#include "chimera/core/status.hpp"
#include "chimera/io/gltf_accessor.hpp"
#include "chimera/io/gltf_errors.hpp"

namespace chimera::io {

using namespace gltf_detail;
namespace tg = tinygltf;

Material convert_material(const tg::Model& g, const tg::Material& gm, int index) {
  Material m;
  m.name = gm.name;
  const auto& pbr = gm.pbrMetallicRoughness;
  if (pbr.baseColorFactor.size() == 4)
    m.base_color = Eigen::Vector4d(pbr.baseColorFactor[0], pbr.baseColorFactor[1], pbr.baseColorFactor[2],
                                   pbr.baseColorFactor[3]);
  if (!m.base_color.allFinite()) fail("material " + std::to_string(index) + " has a non-finite base colour");
  m.metallic = pbr.metallicFactor;
  m.roughness = pbr.roughnessFactor;
  m.double_sided = gm.doubleSided;
  const int tex = pbr.baseColorTexture.index;
  if (tex >= 0) {
    if (tex >= static_cast<int>(g.textures.size()))
      fail("material " + std::to_string(index) + " refers to texture " + std::to_string(tex) + ", which does not exist");
    const int src = g.textures[tex].source;
    if (src >= static_cast<int>(g.images.size()))
      fail("texture " + std::to_string(tex) + " refers to image " + std::to_string(src) + ", which does not exist");
    m.base_color_image = src;  // -1 when the image lives in an extension we do not read
  }
  return m;
}

Image convert_image(const tg::Model& g, const tg::Image& gi, int index) {
  Image im;
  im.name = gi.name;
  if (gi.bufferView >= 0) {
    size_t len = 0;
    const unsigned char* p = view_data(g, gi.bufferView, "image " + std::to_string(index), &len);
    im.bytes.assign(p, p + len);
  } else {
    im.bytes.assign(gi.image.begin(), gi.image.end());
  }
  if (im.bytes.empty()) fail("image " + std::to_string(index) + " has no data");
  im.mime_type = gi.mimeType.empty() ? sniff_image_mime(im.bytes.data(), im.bytes.size()) : gi.mimeType;
  return im;
}

}  // namespace chimera::io
