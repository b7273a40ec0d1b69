// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// A glTF material (its PBR base colour, metallic and roughness factors, double-sidedness and base
// colour texture's image) and a glTF image (its bytes, embedded or from a bufferView, and MIME
// type) as chimera's. Errors are thrown as InputError naming the material, texture or image.
#include "chimera/core/model.hpp"
#include "chimera/io/gltf_extras.hpp"

namespace chimera::io {

// index: the material's index in g, for messages.
Material convert_material(const tinygltf::Model& g, const tinygltf::Material& gm, int index);
Image convert_image(const tinygltf::Model& g, const tinygltf::Image& gi, int index);

}  // namespace chimera::io
