// SPDX-License-Identifier: GPL-3.0-or-later
// glTF 2.0 import (.glb and .gltf) through tinygltf.
//
// Space conventions. glTF poses a skinned vertex v as sum_j w_j G_j IB_j v, where G_j is the world
// transform of joint j and v is in bind space (the skinned mesh node's own transform is ignored).
// Here the transforms of non-joint ancestors are folded into the root joints' rest transforms, so
// global_transforms() of the skeleton reproduces the glTF world transforms, and the vertices are
// moved from bind space to where the file shows them at rest: V = M v with M = G_k IB_k of the
// joint k carrying the most weight, and each inverse bind matrix becomes IB_j M^-1. Posing is then
// exactly what glTF computes, and when the file's rest pose is its bind pose (all G_j IB_j agree)
// skinning at rest gives back V.
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "chimera/core/file.hpp"
#include "chimera/core/geometry.hpp"
#include "chimera/io/formats.hpp"
#include "chimera/io/gltf_extras.hpp"

namespace chimera::io {

namespace fs = std::filesystem;

namespace {

namespace tg = tinygltf;
using nlohmann::json;

static_assert(std::endian::native == std::endian::little, "the glTF reader assumes a little-endian host");

[[noreturn]] void fail(const std::string& message) { throw InputError(message); }

std::string num(double d) {
  std::ostringstream s;
  s << d;
  return s.str();
}

// ----------------------------------------------------------------------------------------------
// Container checks done before tinygltf sees the bytes, for clear messages (and because tinygltf
// 2.7 reads past the end of a GLB whose BIN chunk header claims more than the file holds).

std::uint32_t le32(const std::vector<std::uint8_t>& b, size_t at) {
  return static_cast<std::uint32_t>(b[at]) | static_cast<std::uint32_t>(b[at + 1]) << 8 |
         static_cast<std::uint32_t>(b[at + 2]) << 16 | static_cast<std::uint32_t>(b[at + 3]) << 24;
}

constexpr std::uint32_t kChunkJson = 0x4E4F534A, kChunkBin = 0x004E4942;

// Returns the JSON chunk.
std::string check_glb_container(const std::vector<std::uint8_t>& b) {
  const size_t n = b.size();
  if (n < 12) fail("truncated glb: " + std::to_string(n) + " bytes, shorter than the 12-byte header");
  if (std::memcmp(b.data(), "glTF", 4) != 0) fail("not a glTF binary (wrong magic number, expected 'glTF')");
  const std::uint32_t version = le32(b, 4), length = le32(b, 8);
  if (version != 2) fail("unsupported glb container version " + std::to_string(version) + " (only glTF 2.0 is read)");
  if (length > n) fail("truncated glb: header says " + std::to_string(length) + " bytes, file has " + std::to_string(n));
  if (length < 20) fail("truncated glb: no JSON chunk");
  const std::uint64_t json_len = le32(b, 12);
  if (le32(b, 16) != kChunkJson) fail("malformed glb: the first chunk is not JSON");
  if (20 + json_len > length)
    fail("truncated glb: JSON chunk of " + std::to_string(json_len) + " bytes runs past the end of the file");
  const std::uint64_t at = 20 + json_len;
  if (at < length) {
    if (at + 8 > length) fail("truncated glb: incomplete BIN chunk header");
    const std::uint64_t bin_len = le32(b, at);
    if (le32(b, at + 4) != kChunkBin) fail("malformed glb: the second chunk is not BIN");
    if (at + 8 + bin_len > length)
      fail("truncated glb: BIN chunk of " + std::to_string(bin_len) + " bytes runs past the end of the file");
  }
  return std::string(reinterpret_cast<const char*>(b.data()) + 20, json_len);
}

std::string percent_decode(const std::string& s) {
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && std::isxdigit(static_cast<unsigned char>(s[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(s[i + 2]))) {
      out += static_cast<char>(std::stoi(s.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}

// Missing external files and unsupported compression get their own message before tinygltf
// reports them in its own words.
void precheck_json(const std::string& text, const fs::path& base_dir) {
  json doc = json::parse(text, nullptr, false);
  if (doc.is_discarded()) fail("the glTF JSON does not parse");
  if (!doc.is_object()) fail("the glTF JSON is not an object");
  if (doc.contains("extensionsRequired") && doc["extensionsRequired"].is_array())
    for (const auto& e : doc["extensionsRequired"])
      if (e == "KHR_draco_mesh_compression" || e == "EXT_meshopt_compression")
        fail("the file requires " + e.get<std::string>() + ", which chimera cannot decode");
  for (const char* kind : {"buffers", "images"}) {
    if (!doc.contains(kind) || !doc[kind].is_array()) continue;
    const json& arr = doc[kind];
    for (size_t i = 0; i < arr.size(); ++i) {
      if (!arr[i].is_object() || !arr[i].contains("uri") || !arr[i]["uri"].is_string()) continue;
      const std::string uri = arr[i]["uri"].get<std::string>();
      if (uri.rfind("data:", 0) == 0) continue;
      std::error_code ec;
      const fs::path p = base_dir / percent_decode(uri);
      if (!fs::is_regular_file(p, ec))
        fail(std::string("missing external ") + (kind[0] == 'b' ? "buffer" : "image") + " '" + uri + "' (" + kind +
             "[" + std::to_string(i) + "])");
    }
  }
}

std::string first_line(std::string s) {
  while (!s.empty() && (s.front() == '\n' || s.front() == ' ')) s.erase(0, 1);
  s = s.substr(0, s.find('\n'));
  while (!s.empty() && (s.back() == '.' || s.back() == ' ' || s.back() == '\r')) s.pop_back();
  return s.empty() ? "tinygltf could not read the file" : s;
}

tg::Model load_with_tinygltf(const fs::path& path, const std::vector<std::uint8_t>& bytes, bool binary) {
  if (bytes.size() > 0xFFFFFFF0u) fail("file is larger than 4 GB, the glTF limit");
  const fs::path base = path.parent_path();
  // A .gltf may start with a byte-order mark, which tinygltf's JSON parser rejects.
  const size_t skip = !binary && bytes.size() >= 3 && bytes[0] == 0xEF && bytes[1] == 0xBB && bytes[2] == 0xBF ? 3 : 0;
  precheck_json(binary ? check_glb_container(bytes) : std::string(bytes.begin() + static_cast<long>(skip), bytes.end()),
                base);
  tg::TinyGLTF loader;
  loader.SetImageLoader(&keep_encoded_image, nullptr);
  tg::Model g;
  std::string err, warn;
  bool ok;
  if (binary) {
    ok = loader.LoadBinaryFromMemory(&g, &err, &warn, bytes.data(), static_cast<unsigned>(bytes.size()),
                                     base.string());
  } else {
    ok = loader.LoadASCIIFromString(&g, &err, &warn, reinterpret_cast<const char*>(bytes.data()) + skip,
                                    static_cast<unsigned>(bytes.size() - skip), base.string());
  }
  if (!ok) fail(first_line(err.empty() ? warn : err));
  return g;
}

// ----------------------------------------------------------------------------------------------
// Accessors, bounds-checked and converted to doubles (normalized integers mapped as glTF says).

struct Decoded {
  int count = 0;
  int comps = 0;
  int component_type = 0;
  std::vector<double> v;
  double operator()(int i, int c) const { return v[static_cast<size_t>(i) * comps + c]; }
};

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

// ----------------------------------------------------------------------------------------------
// Nodes.

Eigen::Matrix4d node_matrix(const tg::Node& n, int index) {
  const std::string who = "node " + std::to_string(index);
  if (!n.matrix.empty()) {
    if (n.matrix.size() != 16) fail(who + " has a matrix of " + std::to_string(n.matrix.size()) + " numbers");
    Eigen::Matrix4d m;
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) m(r, c) = n.matrix[c * 4 + r];
    if (!m.allFinite()) fail(who + " has a non-finite matrix");
    return m;
  }
  Trs t;
  if (!n.translation.empty()) {
    if (n.translation.size() != 3) fail(who + " has a translation of " + std::to_string(n.translation.size()) + " numbers");
    t.t = Eigen::Vector3d(n.translation[0], n.translation[1], n.translation[2]);
  }
  if (!n.rotation.empty()) {
    if (n.rotation.size() != 4) fail(who + " has a rotation of " + std::to_string(n.rotation.size()) + " numbers");
    t.r = Eigen::Quaterniond(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]);
  }
  if (!n.scale.empty()) {
    if (n.scale.size() != 3) fail(who + " has a scale of " + std::to_string(n.scale.size()) + " numbers");
    t.s = Eigen::Vector3d(n.scale[0], n.scale[1], n.scale[2]);
  }
  if (!t.t.allFinite() || !t.r.coeffs().allFinite() || !t.s.allFinite()) fail(who + " has a non-finite transform");
  if (!n.rotation.empty() && t.r.norm() < 1e-12) fail(who + " has a zero rotation quaternion");
  return t.matrix();
}

// The node's local transform as TRS, taken as written when it is one.
Trs node_trs(const tg::Node& n, int index) {
  if (!n.matrix.empty()) return Trs::from_matrix(node_matrix(n, index));
  node_matrix(n, index);  // validates
  Trs t;
  if (!n.translation.empty()) t.t = Eigen::Vector3d(n.translation[0], n.translation[1], n.translation[2]);
  if (!n.rotation.empty()) t.r = Eigen::Quaterniond(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]);
  if (!n.scale.empty()) t.s = Eigen::Vector3d(n.scale[0], n.scale[1], n.scale[2]);
  return t;
}

struct Hierarchy {
  std::vector<int> parent;
  std::vector<Eigen::Matrix4d> local, world;
};

Hierarchy build_hierarchy(const tg::Model& g) {
  const int n = static_cast<int>(g.nodes.size());
  Hierarchy h;
  h.parent.assign(n, -1);
  for (int i = 0; i < n; ++i)
    for (int c : g.nodes[i].children) {
      if (c < 0 || c >= n) fail("node " + std::to_string(i) + " has child " + std::to_string(c) + ", which does not exist");
      if (c == i || h.parent[c] != -1) fail("node " + std::to_string(c) + " has more than one parent");
      h.parent[c] = i;
    }
  for (int i = 0; i < n; ++i) {
    int steps = 0;
    for (int p = h.parent[i]; p >= 0; p = h.parent[p])
      if (++steps > n) fail("the node hierarchy has a cycle through node " + std::to_string(i));
  }
  h.local.resize(n);
  for (int i = 0; i < n; ++i) h.local[i] = node_matrix(g.nodes[i], i);
  h.world.assign(n, Eigen::Matrix4d::Zero());
  std::vector<char> done(n, 0);
  for (int i = 0; i < n; ++i) {
    std::vector<int> chain;
    for (int p = i; p >= 0 && !done[p]; p = h.parent[p]) chain.push_back(p);
    for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
      const int p = h.parent[*it];
      h.world[*it] = p < 0 ? h.local[*it] : Eigen::Matrix4d(h.world[p] * h.local[*it]);
      done[*it] = 1;
    }
  }
  return h;
}

// ----------------------------------------------------------------------------------------------
// Folding non-joint ancestors into a root joint: X * (T R S). Translation keys map exactly through
// the affine X; rotation and scale keys are exact when X is a similarity (the usual Z-up or unit
// conversion nodes) and approximated by X's rotation and scale otherwise.

struct Fold {
  bool identity = true;
  bool similarity = true;
  Eigen::Matrix4d X = Eigen::Matrix4d::Identity();
  Eigen::Quaterniond R = Eigen::Quaterniond::Identity();
  Eigen::Vector3d S = Eigen::Vector3d::Ones();

  static Fold of(const Eigen::Matrix4d& X) {
    Fold f;
    f.X = X;
    f.identity = X.isIdentity(0.0);
    if (f.identity) return f;
    const Trs d = Trs::from_matrix(X);
    f.R = d.r;
    f.S = d.s;
    const double smax = d.s.cwiseAbs().maxCoeff();
    f.similarity = d.s.minCoeff() > 0 && (d.s.maxCoeff() - d.s.minCoeff()) <= 1e-9 * smax &&
                   (d.matrix() - X).cwiseAbs().maxCoeff() <= 1e-9 * std::max(1.0, smax);
    return f;
  }
  Trs rest(const Trs& l) const {
    if (identity) return l;
    if (!similarity) return Trs::from_matrix(X * l.matrix());
    Trs o;
    o.t = point(l.t);
    o.r = R * l.r;
    o.s = S.cwiseProduct(l.s);
    return o;
  }
  Eigen::Vector3d point(const Eigen::Vector3d& t) const { return X.topLeftCorner<3, 3>() * t + X.topRightCorner<3, 1>(); }
  Eigen::Vector3d vector(const Eigen::Vector3d& m) const { return X.topLeftCorner<3, 3>() * m; }
};

// Bind matrices stored as floats carry noise of about 1e-7. A bind-to-rest transform that is a
// signed axis permutation (identity, Z-up to Y-up) within that noise is taken exactly, so that float
// coordinates stay exactly representable and a glb round trip returns them bit for bit.
Eigen::Matrix4d snap_axis_aligned(const Eigen::Matrix4d& M, double size) {
  constexpr double tol = 1e-5;
  Eigen::Matrix4d S = Eigen::Matrix4d::Identity();
  for (int r = 0; r < 3; ++r) {
    int nonzero = 0;
    for (int c = 0; c < 3; ++c) {
      const double v = std::round(M(r, c));
      if (std::abs(M(r, c) - v) > tol || std::abs(v) > 1) return M;
      S(r, c) = v;
      nonzero += v != 0;
    }
    if (nonzero != 1) return M;
  }
  if (std::abs(std::abs(S.topLeftCorner<3, 3>().determinant()) - 1) > 0.5) return M;
  for (int r = 0; r < 3; ++r) S(r, 3) = std::abs(M(r, 3)) <= tol * std::max(1.0, size) ? 0.0 : M(r, 3);
  return S;
}

// ----------------------------------------------------------------------------------------------
// Meshes.

struct Block {
  int skin = -1;  // tinygltf skin index, or -1 for a rigid mesh node
  int node = -1;
  MatrixX3d V, N;
  MatrixX2d TC;
  MatrixX4d C;
  bool has_n = false, has_tc = false, has_c = false;
  std::vector<std::vector<Influence>> infl;  // joints index the block's skin.joints
};

struct Piece {
  int block = -1;
  MatrixX3i F;
  int material = -1;
};

constexpr double kWeightSumTolerance = 1e-2;

template <class M>
M to_matrix(const Decoded& d, int cols) {
  M m(d.count, cols);
  for (int i = 0; i < d.count; ++i)
    for (int c = 0; c < cols; ++c) m(i, c) = d(i, c);
  return m;
}

void decode_block(const tg::Model& g, const tg::Primitive& p, const std::string& who, int skin_joints, Block& b) {
  auto attr = [&](const char* name) { auto it = p.attributes.find(name); return it == p.attributes.end() ? -1 : it->second; };
  const Decoded pos = read_accessor(g, attr("POSITION"), who + " POSITION");
  if (pos.comps != 3) fail(who + " POSITION is not VEC3");
  const int n = pos.count;
  b.V = to_matrix<MatrixX3d>(pos, 3);
  auto same_count = [&](const Decoded& d, const char* name) {
    if (d.count != n)
      fail(who + " " + name + " has " + std::to_string(d.count) + " elements for " + std::to_string(n) + " positions");
  };
  if (attr("NORMAL") >= 0) {
    const Decoded d = read_accessor(g, attr("NORMAL"), who + " NORMAL");
    if (d.comps != 3) fail(who + " NORMAL is not VEC3");
    same_count(d, "NORMAL");
    b.N = to_matrix<MatrixX3d>(d, 3);
    b.has_n = true;
  }
  if (attr("TEXCOORD_0") >= 0) {
    const Decoded d = read_accessor(g, attr("TEXCOORD_0"), who + " TEXCOORD_0");
    if (d.comps != 2) fail(who + " TEXCOORD_0 is not VEC2");
    same_count(d, "TEXCOORD_0");
    b.TC = to_matrix<MatrixX2d>(d, 2);
    b.has_tc = true;
  }
  if (attr("COLOR_0") >= 0) {
    const Decoded d = read_accessor(g, attr("COLOR_0"), who + " COLOR_0");
    if (d.comps != 3 && d.comps != 4) fail(who + " COLOR_0 is not VEC3 or VEC4");
    same_count(d, "COLOR_0");
    b.C = MatrixX4d::Ones(n, 4);
    for (int i = 0; i < n; ++i)
      for (int c = 0; c < d.comps; ++c) b.C(i, c) = std::clamp(d(i, c), 0.0, 1.0);
    b.has_c = true;
  }
  if (skin_joints <= 0) return;

  if (attr("JOINTS_0") < 0 || attr("WEIGHTS_0") < 0) fail(who + " is skinned but lacks JOINTS_0 or WEIGHTS_0");
  b.infl.assign(n, {});
  for (int set = 0; set < 2; ++set) {
    const std::string js = "JOINTS_" + std::to_string(set), ws = "WEIGHTS_" + std::to_string(set);
    if (attr(js.c_str()) < 0 && attr(ws.c_str()) < 0) continue;
    if (attr(js.c_str()) < 0 || attr(ws.c_str()) < 0) fail(who + " has " + (attr(js.c_str()) < 0 ? ws : js) + " without its pair");
    const Decoded J = read_accessor(g, attr(js.c_str()), who + " " + js);
    const Decoded W = read_accessor(g, attr(ws.c_str()), who + " " + ws);
    if (J.comps != 4 || W.comps != 4) fail(who + " " + js + " and " + ws + " must be VEC4");
    if (!is_integer_type(J.component_type) || g.accessors[attr(js.c_str())].normalized)
      fail(who + " " + js + " is not unsigned byte or short");
    same_count(J, js.c_str());
    same_count(W, ws.c_str());
    for (int i = 0; i < n; ++i)
      for (int c = 0; c < 4; ++c) {
        const double w = W(i, c);
        if (w < 0) fail(who + ": negative skin weight at vertex " + std::to_string(i));
        // Exporters pad unused slots with arbitrary joints at weight zero; only used slots matter.
        if (w == 0) continue;
        const double j = J(i, c);
        if (j >= skin_joints)
          fail(who + ": joint index " + num(j) + " >= joint count " + std::to_string(skin_joints) + " at vertex " +
               std::to_string(i));
        b.infl[i].push_back({static_cast<int>(j), w});
      }
  }
  for (int i = 0; i < n; ++i) {
    double sum = 0;
    for (const auto& f : b.infl[i]) sum += f.weight;
    if (!(std::abs(sum - 1.0) <= kWeightSumTolerance) || sum == 0)
      fail(who + ": skin weights of vertex " + std::to_string(i) + " sum to " + num(sum));
    for (auto& f : b.infl[i]) f.weight /= sum;
  }
}

MatrixX3i decode_faces(const tg::Model& g, const tg::Primitive& p, const std::string& who, int num_vertices) {
  std::vector<long long> idx;
  if (p.indices >= 0) {
    const Decoded d = read_accessor(g, p.indices, who + " indices");
    if (d.comps != 1 || !is_integer_type(d.component_type) || g.accessors[p.indices].normalized)
      fail(who + " indices are not unsigned integer scalars");
    idx.resize(d.count);
    for (int i = 0; i < d.count; ++i) idx[i] = static_cast<long long>(d.v[i]);
  } else {
    idx.resize(num_vertices);
    for (int i = 0; i < num_vertices; ++i) idx[i] = i;
  }
  for (long long i : idx)
    if (i >= num_vertices) fail(who + ": index " + std::to_string(i) + " >= vertex count " + std::to_string(num_vertices));
  std::vector<Eigen::Vector3i> tris;
  const int mode = p.mode < 0 ? TINYGLTF_MODE_TRIANGLES : p.mode;
  const long long n = static_cast<long long>(idx.size());
  auto tri = [&](long long a, long long b, long long c) {
    tris.emplace_back(static_cast<int>(idx[a]), static_cast<int>(idx[b]), static_cast<int>(idx[c]));
  };
  if (mode == TINYGLTF_MODE_TRIANGLES) {
    if (n % 3) fail(who + " has " + std::to_string(n) + " triangle indices, not a multiple of 3");
    for (long long i = 0; i + 2 < n; i += 3) tri(i, i + 1, i + 2);
  } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
    for (long long i = 0; i + 2 < n; ++i) i % 2 ? tri(i + 1, i, i + 2) : tri(i, i + 1, i + 2);
  } else if (mode == TINYGLTF_MODE_TRIANGLE_FAN) {
    for (long long i = 1; i + 1 < n; ++i) tri(i, i + 1, 0);
  }
  MatrixX3i F(tris.size(), 3);
  for (size_t i = 0; i < tris.size(); ++i) F.row(i) = tris[i].transpose();
  return F;
}

bool is_triangle_mode(int mode) {
  return mode < 0 || mode == TINYGLTF_MODE_TRIANGLES || mode == TINYGLTF_MODE_TRIANGLE_STRIP ||
         mode == TINYGLTF_MODE_TRIANGLE_FAN;
}

void transform_block(Block& b, const Eigen::Matrix4d& M) {
  const Eigen::Matrix3d A = M.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = M.topRightCorner<3, 1>();
  for (int i = 0; i < b.V.rows(); ++i) b.V.row(i) = (A * b.V.row(i).transpose() + t).transpose();
  if (b.has_n) {
    const Eigen::Matrix3d NA = A.inverse().transpose();
    for (int i = 0; i < b.N.rows(); ++i) {
      const Eigen::Vector3d nn = NA * b.N.row(i).transpose();
      b.N.row(i) = nn.norm() > 0 ? Eigen::RowVector3d(nn.normalized().transpose()) : Eigen::RowVector3d::Zero();
    }
  }
}

// ----------------------------------------------------------------------------------------------
// Animations.

Interpolation parse_interpolation(const std::string& s, const std::string& who) {
  if (s.empty() || s == "LINEAR") return Interpolation::Linear;
  if (s == "STEP") return Interpolation::Step;
  if (s == "CUBICSPLINE") return Interpolation::CubicSpline;
  fail(who + " has unknown interpolation '" + s + "'");
}

void read_channel(const tg::Model& g, const tg::Animation& a, const tg::AnimationChannel& ch, const std::string& who,
                  const Fold& fold, JointAnimation& out) {
  if (ch.sampler < 0 || ch.sampler >= static_cast<int>(a.samplers.size()))
    fail(who + " refers to sampler " + std::to_string(ch.sampler) + ", which does not exist");
  const tg::AnimationSampler& s = a.samplers[ch.sampler];
  const Interpolation interp = parse_interpolation(s.interpolation, who);
  const Decoded in = read_accessor(g, s.input, who + " input");
  if (in.comps != 1) fail(who + " input is not SCALAR");
  const Decoded o = read_accessor(g, s.output, who + " output");
  const int per = interp == Interpolation::CubicSpline ? 3 : 1;
  if (o.count != in.count * per)
    fail(who + " has " + std::to_string(o.count) + " output values for " + std::to_string(in.count) + " key times");
  std::vector<double> times(in.v.begin(), in.v.end());
  auto is_tangent = [&](int i) { return per == 3 && i % 3 != 1; };
  if (ch.target_path == "rotation") {
    if (o.comps != 4) fail(who + " rotation output is not VEC4");
    out.rotation.interpolation = interp;
    out.rotation.times = times;
    out.rotation.values.resize(o.count);
    for (int i = 0; i < o.count; ++i) {
      const Eigen::Quaterniond q(o(i, 3), o(i, 0), o(i, 1), o(i, 2));
      out.rotation.values[i] = fold.identity ? q : Eigen::Quaterniond(fold.R * q);
    }
  } else {
    if (o.comps != 3) fail(who + " " + ch.target_path + " output is not VEC3");
    const bool translation = ch.target_path == "translation";
    Track<Eigen::Vector3d>& tr = translation ? out.translation : out.scale;
    tr.interpolation = interp;
    tr.times = times;
    tr.values.resize(o.count);
    for (int i = 0; i < o.count; ++i) {
      Eigen::Vector3d v(o(i, 0), o(i, 1), o(i, 2));
      if (!fold.identity) {
        if (translation) v = is_tangent(i) ? fold.vector(v) : fold.point(v);
        else v = fold.S.cwiseProduct(v);
      }
      tr.values[i] = v;
    }
  }
}

// ----------------------------------------------------------------------------------------------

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

std::string unique_name(std::string name, std::set<std::string>& used) {
  std::string u = name;
  for (int k = 2; !used.insert(u).second; ++k) u = name + "." + std::to_string(k);
  return u;
}

RiggedModel convert(const tg::Model& g) {
  RiggedModel m;
  const Hierarchy h = build_hierarchy(g);
  const int num_nodes = static_cast<int>(g.nodes.size());

  // The scene whose nodes are imported: the default one, else the first, else every root node.
  int scene = g.defaultScene >= 0 ? g.defaultScene : (g.scenes.empty() ? -1 : 0);
  if (scene >= static_cast<int>(g.scenes.size())) fail("default scene " + std::to_string(scene) + " does not exist");
  std::vector<int> roots;
  if (scene >= 0) {
    for (int r : g.scenes[scene].nodes) {
      if (r < 0 || r >= num_nodes) fail("scene " + std::to_string(scene) + " refers to node " + std::to_string(r) + ", which does not exist");
      roots.push_back(r);
    }
  } else {
    for (int i = 0; i < num_nodes; ++i)
      if (h.parent[i] < 0) roots.push_back(i);
  }
  std::vector<int> order;  // scene nodes, depth first
  {
    std::vector<int> stack(roots.rbegin(), roots.rend());
    std::vector<char> seen(num_nodes, 0);
    while (!stack.empty()) {
      const int n = stack.back();
      stack.pop_back();
      if (seen[n]) continue;
      seen[n] = 1;
      order.push_back(n);
      const auto& ch = g.nodes[n].children;
      for (auto it = ch.rbegin(); it != ch.rend(); ++it) stack.push_back(*it);
    }
  }

  // Mesh instances, and the vertices each skin carries.
  struct Instance {
    int node, mesh, skin;
  };
  std::vector<Instance> instances;
  std::map<int, long long> skin_vertices;
  for (int n : order) {
    const tg::Node& node = g.nodes[n];
    if (node.mesh < 0) continue;
    if (node.mesh >= static_cast<int>(g.meshes.size()))
      fail("node " + std::to_string(n) + " refers to mesh " + std::to_string(node.mesh) + ", which does not exist");
    if (node.skin >= static_cast<int>(g.skins.size()))
      fail("node " + std::to_string(n) + " refers to skin " + std::to_string(node.skin) + ", which does not exist");
    instances.push_back({n, node.mesh, node.skin});
    if (node.skin < 0) continue;
    for (const auto& p : g.meshes[node.mesh].primitives) {
      auto it = p.attributes.find("POSITION");
      if (is_triangle_mode(p.mode) && it != p.attributes.end() && it->second >= 0 &&
          it->second < static_cast<int>(g.accessors.size()))
        skin_vertices[node.skin] += static_cast<long long>(g.accessors[it->second].count);
    }
  }

  // A file with several skins: the one covering most vertices defines the skeleton. Meshes of other
  // skins whose joints are all joints of that skeleton join it (exporters often write one skin per
  // mesh over the same armature); meshes bound to unrelated joints are dropped.
  int chosen = -1;
  for (const auto& [skin, count] : skin_vertices)
    if (chosen < 0 || count > skin_vertices[chosen]) chosen = skin;

  std::map<int, int> node_joint;  // node -> joint index in skin.joints order
  std::vector<Fold> folds;
  std::vector<int> old_to_new;
  std::vector<Eigen::Matrix4d> chosen_ib;
  if (chosen >= 0) {
    const tg::Skin& skin = g.skins[chosen];
    const int J = static_cast<int>(skin.joints.size());
    const std::string who = "skin " + std::to_string(chosen);
    if (J == 0) fail(who + " has no joints");
    for (int k = 0; k < J; ++k) {
      const int n = skin.joints[k];
      if (n < 0 || n >= num_nodes) fail(who + " lists node " + std::to_string(n) + ", which does not exist");
      if (!node_joint.emplace(n, k).second) fail(who + " lists node " + std::to_string(n) + " twice");
    }
    Skeleton& s = m.skeleton;
    s.joints.resize(J);
    folds.resize(J);
    std::set<std::string> names;
    for (int k = 0; k < J; ++k) {
      const int n = skin.joints[k];
      Eigen::Matrix4d X = Eigen::Matrix4d::Identity();
      int p = h.parent[n];
      for (; p >= 0 && !node_joint.count(p); p = h.parent[p]) X = h.local[p] * X;
      Joint& jt = s.joints[k];
      jt.parent = p >= 0 ? node_joint[p] : -1;
      folds[k] = Fold::of(X);
      jt.rest = folds[k].rest(node_trs(g.nodes[n], n));
      const std::string base = g.nodes[n].name.empty() ? "joint_" + std::to_string(k) : g.nodes[n].name;
      jt.name = unique_name(base, names);
      const auto& ex = g.nodes[n].extras;
      if (ex.IsObject() && ex.Has("label") && ex.Get("label").IsString()) jt.label = ex.Get("label").Get<std::string>();
      if (ex.IsObject() && ex.Has("source_model") && ex.Get("source_model").IsString())
        jt.source_model = ex.Get("source_model").Get<std::string>();
      if (ex.IsObject() && ex.Has("source_joint") && ex.Get("source_joint").IsString())
        jt.source_joint = ex.Get("source_joint").Get<std::string>();
    }
    chosen_ib.assign(J, Eigen::Matrix4d::Identity());
    if (skin.inverseBindMatrices >= 0) {
      const Decoded ib = read_accessor(g, skin.inverseBindMatrices, who + " inverseBindMatrices");
      if (ib.comps != 16) fail(who + " inverseBindMatrices is not MAT4");
      if (ib.count < J)
        fail(who + " has " + std::to_string(ib.count) + " inverse bind matrices for " + std::to_string(J) + " joints");
      for (int k = 0; k < J; ++k)
        for (int c = 0; c < 4; ++c)
          for (int r = 0; r < 4; ++r) chosen_ib[k](r, c) = ib(k, c * 4 + r);
    }
    bool parents_first = true;
    for (int k = 0; k < J; ++k) parents_first &= s.joints[k].parent < k;
    old_to_new.resize(J);
    for (int k = 0; k < J; ++k) old_to_new[k] = k;
    if (!parents_first) {
      old_to_new = sort_topologically(s);
      std::vector<Eigen::Matrix4d> ib(J);
      std::vector<Fold> f(J);
      for (int k = 0; k < J; ++k) {
        ib[old_to_new[k]] = chosen_ib[k];
        f[old_to_new[k]] = folds[k];
      }
      chosen_ib = ib;
      folds = f;
    }
    for (auto& [node, k] : node_joint) k = old_to_new[k];
  }
  const int J = m.skeleton.size();

  // Per skin that joins the skeleton: skin.joints index -> joint.
  std::map<int, std::vector<int>> skin_map;
  if (chosen >= 0)
    for (const auto& [skin, count] : skin_vertices) {
      std::vector<int> map;
      bool ok = true;
      for (int n : g.skins[skin].joints) {
        auto it = node_joint.find(n);
        if (it == node_joint.end()) {
          ok = false;
          break;
        }
        map.push_back(it->second);
      }
      if (ok) skin_map[skin] = map;
    }

  // Decode the primitives. Primitives that share their attribute accessors (as this project's
  // writer emits one per material) share one vertex block, so vertex order survives a round trip.
  std::vector<Block> blocks;
  std::vector<Piece> pieces;
  std::map<std::tuple<int, int, std::vector<int>>, int> block_of;
  for (const auto& inst : instances) {
    const bool skinned = inst.skin >= 0;
    if (skinned && !skin_map.count(inst.skin)) continue;
    const tg::Mesh& mesh = g.meshes[inst.mesh];
    for (size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
      const tg::Primitive& p = mesh.primitives[pi];
      if (!is_triangle_mode(p.mode)) continue;  // points and lines are no surface
      const std::string who = "mesh " + std::to_string(inst.mesh) + " primitive " + std::to_string(pi);
      if (!p.attributes.count("POSITION")) fail(who + " has no POSITION attribute");
      if (p.material >= static_cast<int>(g.materials.size()))
        fail(who + " refers to material " + std::to_string(p.material) + ", which does not exist");
      std::vector<int> key;
      for (const char* a : {"POSITION", "NORMAL", "TEXCOORD_0", "COLOR_0", "JOINTS_0", "WEIGHTS_0", "JOINTS_1", "WEIGHTS_1"}) {
        auto it = p.attributes.find(a);
        key.push_back(it == p.attributes.end() ? -1 : it->second);
      }
      const auto bkey = std::make_tuple(skinned ? inst.skin : -1, skinned ? -1 : inst.node, key);
      auto it = block_of.find(bkey);
      int bi;
      if (it != block_of.end()) {
        bi = it->second;
      } else {
        Block b;
        b.skin = skinned ? inst.skin : -1;
        b.node = inst.node;
        decode_block(g, p, who, skinned ? static_cast<int>(g.skins[inst.skin].joints.size()) : 0, b);
        bi = static_cast<int>(blocks.size());
        blocks.push_back(std::move(b));
        block_of.emplace(bkey, bi);
      }
      Piece piece;
      piece.block = bi;
      piece.F = decode_faces(g, p, who, static_cast<int>(blocks[bi].V.rows()));
      piece.material = p.material;
      if (piece.F.rows()) pieces.push_back(std::move(piece));
    }
  }
  if (pieces.empty()) fail("empty mesh: no triangles in the scene");

  // Bind space -> rest space per skin (see the top of this file).
  const std::vector<Eigen::Matrix4d> G = J ? rest_global_transforms(m.skeleton) : std::vector<Eigen::Matrix4d>{};
  std::map<int, Eigen::Matrix4d> bind_to_rest;
  for (const auto& [skin, map] : skin_map) {
    std::vector<double> total(map.size(), 0.0);
    for (const auto& b : blocks)
      if (b.skin == skin)
        for (const auto& row : b.infl)
          for (const auto& f : row) total[f.joint] += f.weight;
    const int k = static_cast<int>(std::max_element(total.begin(), total.end()) - total.begin());
    Eigen::Matrix4d ib = Eigen::Matrix4d::Identity();
    if (skin == chosen) {
      ib = chosen_ib[map[k]];
    } else if (g.skins[skin].inverseBindMatrices >= 0) {
      const Decoded d = read_accessor(g, g.skins[skin].inverseBindMatrices, "skin " + std::to_string(skin) + " inverseBindMatrices");
      if (d.comps != 16 || d.count <= k) fail("skin " + std::to_string(skin) + " has too few inverse bind matrices");
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) ib(r, c) = d(k, c * 4 + r);
    }
    double size = 0;
    for (const auto& b : blocks)
      if (b.skin == skin) size = std::max(size, bounding_box(b.V).diagonal());
    const Eigen::Matrix4d M = snap_axis_aligned(G[map[k]] * ib, size);
    const double det = M.topLeftCorner<3, 3>().determinant();
    if (!std::isfinite(det) || std::abs(det) < 1e-12)
      fail("skin " + std::to_string(skin) + ": the inverse bind matrix of joint '" + m.skeleton.joints[map[k]].name +
           "' is singular");
    bind_to_rest[skin] = M;
  }
  if (chosen >= 0) {
    const Eigen::Matrix4d Minv = bind_to_rest[chosen].inverse();
    for (int j = 0; j < J; ++j) {
      Eigen::Matrix4d ib = chosen_ib[j] * Minv;
      ib.row(3) << 0, 0, 0, 1;
      m.skeleton.joints[j].inverse_bind = ib;
    }
  }
  for (auto& b : blocks) transform_block(b, b.skin >= 0 ? bind_to_rest[b.skin] : h.world[b.node]);

  // Rigid mesh nodes in a rigged model follow their nearest joint ancestor (else the first root).
  for (auto& b : blocks) {
    if (b.skin >= 0 || !J) continue;
    int j = 0;
    for (int p = b.node; p >= 0; p = h.parent[p])
      if (auto it = node_joint.find(p); it != node_joint.end()) {
        j = it->second;
        break;
      }
    b.infl.assign(b.V.rows(), std::vector<Influence>{Influence{j, 1.0}});
  }

  // Assemble one mesh; corner tables index the per-vertex tables until welding.
  Mesh& mesh = m.mesh;
  std::vector<int> offset(blocks.size());
  int nv = 0, nf = 0;
  bool any_tc = false, any_n = false, any_c = false, any_mat = false, missing_mat = false;
  for (size_t i = 0; i < blocks.size(); ++i) {
    offset[i] = nv;
    nv += static_cast<int>(blocks[i].V.rows());
    any_tc |= blocks[i].has_tc;
    any_n |= blocks[i].has_n;
    any_c |= blocks[i].has_c;
  }
  for (const auto& p : pieces) {
    nf += static_cast<int>(p.F.rows());
    any_mat |= p.material >= 0;
    missing_mat |= p.material < 0;
  }
  mesh.V.resize(nv, 3);
  mesh.F.resize(nf, 3);
  if (any_tc) mesh.TC = MatrixX2d::Zero(nv, 2);
  if (any_n) mesh.N = MatrixX3d::Zero(nv, 3);
  if (any_c) mesh.C = MatrixX4d::Ones(nv, 4);
  std::vector<std::vector<Influence>> infl(J ? nv : 0);
  for (size_t i = 0; i < blocks.size(); ++i) {
    const Block& b = blocks[i];
    const int o = offset[i], n = static_cast<int>(b.V.rows());
    mesh.V.middleRows(o, n) = b.V;
    if (b.has_tc) mesh.TC.middleRows(o, n) = b.TC;
    if (b.has_n) mesh.N.middleRows(o, n) = b.N;
    if (b.has_c) mesh.C.middleRows(o, n) = b.C;
    if (J) {
      const std::vector<int>* map = b.skin >= 0 ? &skin_map[b.skin] : nullptr;
      for (int v = 0; v < n; ++v)
        for (const auto& f : b.infl[v]) infl[o + v].push_back({map ? (*map)[f.joint] : f.joint, f.weight});
    }
  }
  m.materials.reserve(g.materials.size() + 1);
  for (size_t i = 0; i < g.materials.size(); ++i) m.materials.push_back(convert_material(g, g.materials[i], static_cast<int>(i)));
  const int default_material = static_cast<int>(m.materials.size());
  if (any_mat && missing_mat) m.materials.push_back(Material{"default"});
  if (any_mat) mesh.FM.resize(nf);
  int f0 = 0;
  for (const auto& p : pieces) {
    const int n = static_cast<int>(p.F.rows());
    mesh.F.middleRows(f0, n) = (p.F.array() + offset[p.block]).matrix();
    if (any_mat) mesh.FM.segment(f0, n).setConstant(p.material >= 0 ? p.material : default_material);
    f0 += n;
  }
  if (any_tc) mesh.FTC = mesh.F;
  if (any_n) {
    mesh.FN = mesh.F;
    // Blocks without normals get area-weighted ones from their own faces.
    const MatrixX3d VN = vertex_normals(mesh.V, mesh.F);
    for (size_t i = 0; i < blocks.size(); ++i)
      if (!blocks[i].has_n) mesh.N.middleRows(offset[i], blocks[i].V.rows()) = VN.middleRows(offset[i], blocks[i].V.rows());
  }
  if (J) m.weights = make_weights(nv, J, infl);

  for (size_t i = 0; i < g.images.size(); ++i) m.images.push_back(convert_image(g, g.images[i], static_cast<int>(i)));

  // Animations: channels on joints become tracks; morph weights and other nodes are not ours.
  std::set<std::string> clip_names;
  for (size_t ai = 0; ai < g.animations.size(); ++ai) {
    const tg::Animation& a = g.animations[ai];
    Clip clip;
    std::map<int, size_t> channel_of;
    for (size_t ci = 0; ci < a.channels.size(); ++ci) {
      const auto& ch = a.channels[ci];
      auto it = node_joint.find(ch.target_node);
      if (it == node_joint.end()) continue;
      if (ch.target_path != "translation" && ch.target_path != "rotation" && ch.target_path != "scale") continue;
      const int j = it->second;
      auto [slot, inserted] = channel_of.emplace(j, clip.channels.size());
      if (inserted) {
        clip.channels.emplace_back();
        clip.channels.back().joint = j;
      }
      const std::string who = "animation " + std::to_string(ai) + " channel " + std::to_string(ci);
      read_channel(g, a, ch, who, folds[j], clip.channels[slot->second]);
    }
    if (clip.channels.empty()) continue;  // nothing of it moves the skeleton
    if (a.extras.IsObject() && a.extras.Has("chimera_source") && a.extras.Get("chimera_source").IsString()) {
      const auto& cn = a.extras.Has("clip") ? a.extras.Get("clip") : tg::Value();
      clip.name = cn.IsString() ? cn.Get<std::string>() : a.name;
      m.source_clips.push_back({a.extras.Get("chimera_source").Get<std::string>(), std::move(clip)});
      continue;
    }
    // three.js names unnamed clips the same way, so viewers and the CLI agree.
    clip.name = unique_name(a.name.empty() ? "animation_" + std::to_string(ai) : a.name, clip_names);
    m.clips.push_back(std::move(clip));
  }

  if (scene >= 0) {
    const auto& ex = g.scenes[scene].extras;
    if (ex.IsObject() && ex.Has("chimera")) m.meta = metadata_from_json(to_json(ex.Get("chimera")));
    for (auto& p : m.meta.parts)
      for (int& j : p.joints)
        if (j >= 0 && j < static_cast<int>(old_to_new.size())) j = old_to_new[j];
  }

  // Weld here rather than leave it to load_model: the metadata's part faces and boundary loops
  // index the welded mesh that was written.
  weld_model(m);
  for (size_t i = 0; i < m.meta.parts.size(); ++i) {
    const Part& p = m.meta.parts[i];
    const std::string who = "scene extras chimera.parts[" + std::to_string(i) + "]";
    for (int f : p.faces)
      if (f >= m.mesh.num_faces()) fail(who + " refers to face " + std::to_string(f) + " of " + std::to_string(m.mesh.num_faces()));
    for (int j : p.joints)
      if (j >= J) fail(who + " refers to joint " + std::to_string(j) + " of " + std::to_string(J));
    for (const auto& l : p.boundary_loops)
      for (int v : l)
        if (v >= m.mesh.num_vertices())
          fail(who + " refers to vertex " + std::to_string(v) + " of " + std::to_string(m.mesh.num_vertices()));
  }
  return m;
}

}  // namespace

Result<RiggedModel> read_gltf(const fs::path& path) {
  return guard(path.string(), [&]() -> RiggedModel {
    auto bytes = read_file_bytes(path);
    if (!bytes) throw InputError(bytes.error().message);
    const auto& b = bytes.value();
    if (b.empty()) fail("empty file");
    const bool magic = b.size() >= 4 && std::memcmp(b.data(), "glTF", 4) == 0;
    const bool binary = magic || lower_extension(path) == "glb";
    return convert(load_with_tinygltf(path, b, binary));
  });
}

}  // namespace chimera::io
