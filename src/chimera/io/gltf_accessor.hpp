// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// glTF accessors read bounds-checked and converted to doubles (normalized integers mapped as the
// glTF 2.0 specification, section 3.11, says). Errors are thrown as InputError (one line naming
// the accessor and what it is for), converted to a Result by read_gltf.
#include <string>
#include <vector>

#include "chimera/io/gltf_extras.hpp"

namespace chimera::io {

// count elements of comps components each, row-major.
struct Decoded {
  int count = 0;
  int comps = 0;
  int component_type = 0;
  std::vector<double> v;
  double operator()(int i, int c) const { return v[static_cast<size_t>(i) * comps + c]; }
};

// The number of components of an accessor type (SCALAR 1 ... MAT4 16), 0 for an unknown one.
int components_of(int type);
// Bytes per component of a component type, 0 for an unknown one.
size_t component_size(int ctype);
bool is_integer_type(int ctype);
// The bytes of bufferView `view`, checked against its buffer; their count in *length.
const unsigned char* view_data(const tinygltf::Model& g, int view, const std::string& who, size_t* length);
// Accessor `index` of g; `what` names its use in messages ("mesh 0 POSITION").
Decoded read_accessor(const tinygltf::Model& g, int index, const std::string& what);

}  // namespace chimera::io
