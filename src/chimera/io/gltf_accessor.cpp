// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/io/gltf_accessor.hpp"

#include <cstdint>
#include <cstring>
#include <sstream>

#include "chimera/core/status.hpp"
#include "chimera/io/gltf_errors.hpp"

namespace chimera::io {

using namespace gltf_detail;

namespace tg = tinygltf;

int components_of(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    case TINYGLTF_TYPE_MAT4: return 16;
    default: return 0;  // MAT2/MAT3 have column padding rules we never need
  }
}

size_t component_size(int ctype) {
  switch (ctype) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;
  }
}

double read_component(const unsigned char* p, int ctype, bool normalized) {
  switch (ctype) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      std::int8_t x;
      std::memcpy(&x, p, 1);
      return normalized ? std::max(x / 127.0, -1.0) : x;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? p[0] / 255.0 : p[0];
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      std::int16_t x;
      std::memcpy(&x, p, 2);
      return normalized ? std::max(x / 32767.0, -1.0) : x;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      std::uint16_t x;
      std::memcpy(&x, p, 2);
      return normalized ? x / 65535.0 : x;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      std::uint32_t x;
      std::memcpy(&x, p, 4);
      return x;
    }
    default: {
      float x;
      std::memcpy(&x, p, 4);
      return x;
    }
  }
}

// Bytes of a bufferView, checked against its buffer.
const unsigned char* view_data(const tg::Model& g, int view, const std::string& who, size_t* length) {
  if (view < 0 || view >= static_cast<int>(g.bufferViews.size()))
    fail(who + " refers to bufferView " + std::to_string(view) + ", which does not exist");
  const tg::BufferView& bv = g.bufferViews[view];
  if (bv.buffer < 0 || bv.buffer >= static_cast<int>(g.buffers.size()))
    fail("bufferView " + std::to_string(view) + " refers to buffer " + std::to_string(bv.buffer) + ", which does not exist");
  const auto& data = g.buffers[bv.buffer].data;
  if (static_cast<std::uint64_t>(bv.byteOffset) + bv.byteLength > data.size())
    fail("bufferView " + std::to_string(view) + " runs past the end of buffer " + std::to_string(bv.buffer) + " (" +
         std::to_string(bv.byteOffset + bv.byteLength) + " > " + std::to_string(data.size()) + " bytes)");
  *length = bv.byteLength;
  return data.data() + bv.byteOffset;
}

// Values (count x components) of an accessor without a bufferView: 2^24 doubles = 128 MB.
constexpr size_t kMaxZeroAccessorValues = size_t(1) << 24;

Decoded read_accessor(const tg::Model& g, int index, const std::string& what) {
  if (index < 0 || index >= static_cast<int>(g.accessors.size()))
    fail(what + " refers to accessor " + std::to_string(index) + ", which does not exist");
  const tg::Accessor& a = g.accessors[index];
  const std::string name = "accessor " + std::to_string(index) + " (" + what + ")";
  Decoded d;
  d.comps = components_of(a.type);
  d.component_type = a.componentType;
  const size_t csize = component_size(a.componentType);
  if (!d.comps) fail(name + " has an unsupported element type");
  if (!csize) fail(name + " has an unsupported component type " + std::to_string(a.componentType));
  const size_t elem = d.comps * csize;
  if (a.count > (1u << 28)) fail(name + " has too many elements (" + std::to_string(a.count) + ")");
  // Sizes are checked before anything is allocated: a 200-byte file claiming 2^28 MAT4 elements
  // must not ask for 32 GB of doubles. With a bufferView the data bounds the count; without one
  // the accessor is zeros (plus sparse values), which no real model needs more of than this.
  if (a.bufferView >= 0 && a.count > 0) {
    size_t len = 0;
    view_data(g, a.bufferView, name, &len);
    const size_t stride = g.bufferViews[a.bufferView].byteStride ? g.bufferViews[a.bufferView].byteStride : elem;
    const std::uint64_t need = static_cast<std::uint64_t>(a.byteOffset) + (a.count - 1) * static_cast<std::uint64_t>(stride) + elem;
    if (need > len)
      fail(name + " reads past the end of bufferView " + std::to_string(a.bufferView) + " (" + std::to_string(need) +
           " > " + std::to_string(len) + " bytes)");
  } else if (a.count * d.comps > kMaxZeroAccessorValues) {
    fail(name + " has " + std::to_string(a.count) + " elements and no bufferView (at most " +
         std::to_string(kMaxZeroAccessorValues / d.comps) + ")");
  }
  d.count = static_cast<int>(a.count);
  d.v.assign(a.count * d.comps, 0.0);
  auto read_into = [&](const unsigned char* element, int row) {
    for (int c = 0; c < d.comps; ++c)
      d.v[static_cast<size_t>(row) * d.comps + c] = read_component(element + c * csize, a.componentType, a.normalized);
  };
  if (a.bufferView >= 0 && a.count > 0) {
    size_t len = 0;
    const unsigned char* base = view_data(g, a.bufferView, name, &len);
    const auto& bv = g.bufferViews[a.bufferView];
    const size_t stride = bv.byteStride ? bv.byteStride : elem;
    for (int i = 0; i < d.count; ++i) read_into(base + a.byteOffset + static_cast<size_t>(i) * stride, i);
  }
  if (a.sparse.isSparse) {
    const int n = a.sparse.count;
    if (n < 0 || static_cast<size_t>(n) > a.count) fail(name + " has an invalid sparse count");
    const int itype = a.sparse.indices.componentType;
    const size_t isize = component_size(itype);
    if (itype != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && itype != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        itype != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
      fail(name + " has sparse indices of an unsupported type");
    size_t ilen = 0, vlen = 0;
    const unsigned char* ib = view_data(g, a.sparse.indices.bufferView, name + " sparse indices", &ilen);
    const unsigned char* vb = view_data(g, a.sparse.values.bufferView, name + " sparse values", &vlen);
    if (a.sparse.indices.byteOffset < 0 || a.sparse.values.byteOffset < 0 ||
        static_cast<std::uint64_t>(a.sparse.indices.byteOffset) + static_cast<std::uint64_t>(n) * isize > ilen ||
        static_cast<std::uint64_t>(a.sparse.values.byteOffset) + static_cast<std::uint64_t>(n) * elem > vlen)
      fail(name + " sparse data runs past the end of its bufferView");
    for (int k = 0; k < n; ++k) {
      const double at = read_component(ib + a.sparse.indices.byteOffset + k * isize, itype, false);
      if (at >= d.count) fail(name + " has a sparse index out of range");
      read_into(vb + a.sparse.values.byteOffset + k * elem, static_cast<int>(at));
    }
  }
  if (a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT)
    for (double x : d.v)
      if (!std::isfinite(x)) fail(name + " contains NaN or Inf values");
  return d;
}

bool is_integer_type(int ctype) {
  return ctype == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE || ctype == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ||
         ctype == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
}

}  // namespace chimera::io
