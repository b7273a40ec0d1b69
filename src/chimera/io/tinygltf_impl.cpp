// SPDX-License-Identifier: GPL-3.0-or-later
// The one translation unit that compiles tinygltf's implementation (with the configuration of
// gltf_extras.hpp: no stb codecs, images stay encoded).
#define TINYGLTF_IMPLEMENTATION
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wall"
#pragma GCC diagnostic ignored "-Wextra"
#include "chimera/io/gltf_extras.hpp"
#pragma GCC diagnostic pop
