// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Internal to the glTF reader and writer: tinygltf as this project configures it, and chimera's
// metadata carried in glTF `extras`.
//
// Every translation unit that includes tiny_gltf.h must see the same configuration macros (they
// change the TinyGLTF class layout defaults), so include it only through this header.
#ifndef TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE
#endif
#ifndef TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#endif
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#include <tiny_gltf.h>
#pragma GCC diagnostic pop

#include <nlohmann/json.hpp>
#include <string>

#include "chimera/core/model.hpp"

namespace chimera::io {

// tinygltf image callback that decodes nothing: for data URIs and external files it stores the
// encoded bytes in image->image as they are (mimeType sniffed when the file gives none). Images in
// a bufferView are left empty here, since tinygltf hands this callback a pointer it has not bounds
// checked; the reader copies those bytes itself.
bool keep_encoded_image(tinygltf::Image* image, int image_index, std::string* err, std::string* warn,
                        int req_width, int req_height, const unsigned char* bytes, int size, void* user);

// "image/png", "image/jpeg" or "" from the first bytes of an encoded image.
std::string sniff_image_mime(const unsigned char* bytes, size_t size);

nlohmann::json to_json(const tinygltf::Value& v);
tinygltf::Value to_value(const nlohmann::json& j);

// The object stored as scene.extras.chimera.
nlohmann::json metadata_to_json(const Metadata& meta);
// Reads what metadata_to_json wrote; fields that are absent keep their defaults. Throws InputError
// naming the field when one has the wrong type.
Metadata metadata_from_json(const nlohmann::json& j);

}  // namespace chimera::io
