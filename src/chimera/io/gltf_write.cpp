// SPDX-License-Identifier: GPL-3.0-or-later
// glTF 2.0 export (.glb, or .gltf with the buffer embedded as a data URI) through tinygltf.
//
// Layout: one buffer (tinygltf puts only buffer 0 into the GLB BIN chunk); one vertex per unique
// (vertex, UV corner, normal corner) triple, ordered by welded vertex so that reading the file back
// and welding gives the same vertex indices; one primitive per material, all sharing the vertex
// accessors; the skinned mesh node at the scene root and the joints as a node tree beside it.
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <limits>
#include <cstring>
#include <fstream>
#include <map>
#include <numeric>
#include <unordered_map>

#include "chimera/core/file.hpp"
#include "chimera/core/geometry.hpp"
#include "chimera/io/formats.hpp"
#include "chimera/io/gltf_extras.hpp"

namespace chimera::io {

namespace fs = std::filesystem;

namespace {

namespace tg = tinygltf;

constexpr int kMaxSlots = 8;  // JOINTS_0/WEIGHTS_0 and JOINTS_1/WEIGHTS_1

// Appends typed data to the single buffer, each view 4-byte aligned as glTF requires.
class BufferBuilder {
 public:
  explicit BufferBuilder(tg::Model& g) : g_(g) {}

  int view(const void* data, size_t bytes, int target) {
    while (data_.size() % 4) data_.push_back(0);
    tg::BufferView bv;
    bv.buffer = 0;
    bv.byteOffset = data_.size();
    bv.byteLength = bytes;
    bv.target = target;
    const auto* p = static_cast<const unsigned char*>(data);
    data_.insert(data_.end(), p, p + bytes);
    g_.bufferViews.push_back(bv);
    return static_cast<int>(g_.bufferViews.size()) - 1;
  }

  template <class T>
  int accessor(const std::vector<T>& values, int component_type, int type, int comps, int target,
               bool with_bounds = false) {
    tg::Accessor a;
    a.bufferView = view(values.data(), values.size() * sizeof(T), target);
    a.byteOffset = 0;
    a.componentType = component_type;
    a.type = type;
    a.count = values.size() / comps;
    if (with_bounds && a.count) {
      a.minValues.assign(comps, std::numeric_limits<double>::infinity());
      a.maxValues.assign(comps, -std::numeric_limits<double>::infinity());
      for (size_t i = 0; i < values.size(); ++i) {
        const double v = static_cast<double>(values[i]);
        a.minValues[i % comps] = std::min(a.minValues[i % comps], v);
        a.maxValues[i % comps] = std::max(a.maxValues[i % comps], v);
      }
    }
    g_.accessors.push_back(a);
    return static_cast<int>(g_.accessors.size()) - 1;
  }

  void finish() {
    while (data_.size() % 4) data_.push_back(0);
    tg::Buffer b;
    b.data = std::move(data_);
    g_.buffers = {std::move(b)};
  }

 private:
  tg::Model& g_;
  std::vector<unsigned char> data_;
};

struct Corner {
  int v, t, n;
  bool operator==(const Corner& o) const { return v == o.v && t == o.t && n == o.n; }
};
struct CornerHash {
  size_t operator()(const Corner& c) const {
    std::uint64_t h = static_cast<std::uint32_t>(c.v);
    h = h * 0x9E3779B97F4A7C15ull ^ static_cast<std::uint32_t>(c.t);
    h = h * 0x9E3779B97F4A7C15ull ^ static_cast<std::uint32_t>(c.n);
    return static_cast<size_t>(h ^ (h >> 29));
  }
};

// Weights as floats whose float sum is exactly 1, the largest absorbing the rounding.
std::array<float, kMaxSlots> exact_float_weights(const std::vector<Influence>& row, int slots) {
  std::array<float, kMaxSlots> w{};
  const int n = std::min<int>(static_cast<int>(row.size()), slots);
  for (int i = 0; i < n; ++i) w[i] = static_cast<float>(row[i].weight);
  for (int iter = 0; iter < 8; ++iter) {
    float rest = 0.0f;
    for (int i = 1; i < slots; ++i) rest += w[i];
    w[0] = 1.0f - rest;
    float sum = 0.0f;
    for (int i = 0; i < slots; ++i) sum += w[i];
    if (sum == 1.0f) break;
    w[0] = std::nextafter(w[0], sum > 1.0f ? 0.0f : 2.0f);
    sum = 0.0f;
    for (int i = 0; i < slots; ++i) sum += w[i];
    if (sum == 1.0f) break;
  }
  return w;
}

Eigen::Quaterniond unit(const Eigen::Quaterniond& q) {
  const double n = q.norm();
  return n > 0 ? Eigen::Quaterniond(q.coeffs() / n) : Eigen::Quaterniond::Identity();
}

// The model's images (those with a known type) and its materials, base colour textures bound
// only when the mesh has UVs (a texture needs TEXCOORD_0), one shared linear sampler.
void add_materials(const RiggedModel& m, bool has_uv, BufferBuilder& buf, tg::Model& g) {
  std::vector<int> texture_of(m.images.size(), -1), image_out(m.images.size(), -1);
  for (size_t i = 0; i < m.images.size(); ++i) {
    const Image& im = m.images[i];
    tg::Image gi;
    gi.name = im.name;
    gi.mimeType = im.mime_type.empty() ? sniff_image_mime(im.bytes.data(), im.bytes.size()) : im.mime_type;
    // An embedded image must say its type; an untyped blob would make the file invalid.
    if (gi.mimeType.empty() || im.bytes.empty()) continue;
    gi.bufferView = buf.view(im.bytes.data(), im.bytes.size(), 0);
    image_out[i] = static_cast<int>(g.images.size());
    g.images.push_back(std::move(gi));
  }
  for (const auto& mat : m.materials) {
    tg::Material gm;
    gm.name = mat.name;
    gm.doubleSided = mat.double_sided;
    auto& pbr = gm.pbrMetallicRoughness;
    pbr.baseColorFactor.resize(4);
    for (int c = 0; c < 4; ++c) pbr.baseColorFactor[c] = std::clamp(mat.base_color[c], 0.0, 1.0);
    pbr.metallicFactor = std::clamp(mat.metallic, 0.0, 1.0);
    pbr.roughnessFactor = std::clamp(mat.roughness, 0.0, 1.0);
    // A texture needs TEXCOORD_0; without UVs the binding would be invalid, so it is left out.
    const int img = mat.base_color_image;
    if (has_uv && img >= 0 && img < static_cast<int>(m.images.size()) && image_out[img] >= 0) {
      if (texture_of[img] < 0) {
        if (g.samplers.empty()) {
          tg::Sampler s;
          s.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
          s.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
          s.wrapS = s.wrapT = TINYGLTF_TEXTURE_WRAP_REPEAT;
          g.samplers.push_back(s);
        }
        tg::Texture t;
        t.sampler = 0;
        t.source = image_out[img];
        g.textures.push_back(t);
        texture_of[img] = static_cast<int>(g.textures.size()) - 1;
      }
      pbr.baseColorTexture.index = texture_of[img];
    }
    g.materials.push_back(std::move(gm));
  }
}

// JOINTS_n / WEIGHTS_n of the split vertices (in `order`): each vertex's largest weights, at
// most max_influences (4 a set, 8 at most), cut by top_influences and stored as floats that sum
// to exactly 1; an unweighted vertex follows the first root.
void add_skin_attributes(const SkinWeights& W, int max_influences, const std::vector<Corner>& splits,
                         const std::vector<int>& order, BufferBuilder& buf, tg::Primitive& proto) {
  const int ns = static_cast<int>(order.size());
  const int cap = std::min(max_influences, std::max(1, chimera::max_influences(W)));
  const int slots = cap > 4 ? 8 : 4;
  const auto top = top_influences(W, cap);
  std::vector<std::uint16_t> joints(static_cast<size_t>(ns) * slots, 0);
  std::vector<float> weights(static_cast<size_t>(ns) * slots, 0.0f);
  for (int i = 0; i < ns; ++i) {
    std::vector<Influence> row = top[splits[order[i]].v];
    if (row.empty()) row.push_back({0, 1.0});  // unweighted vertex: follow the first root
    const auto w = exact_float_weights(row, slots);
    for (int s = 0; s < static_cast<int>(row.size()) && s < slots; ++s) {
      if (w[s] == 0.0f) continue;
      joints[static_cast<size_t>(i) * slots + s] = static_cast<std::uint16_t>(row[s].joint);
      weights[static_cast<size_t>(i) * slots + s] = w[s];
    }
  }
  for (int set = 0; set * 4 < slots; ++set) {
    std::vector<std::uint16_t> j4;
    std::vector<float> w4;
    j4.reserve(4 * ns);
    w4.reserve(4 * ns);
    for (int i = 0; i < ns; ++i)
      for (int s = 0; s < 4; ++s) {
        j4.push_back(joints[static_cast<size_t>(i) * slots + set * 4 + s]);
        w4.push_back(weights[static_cast<size_t>(i) * slots + set * 4 + s]);
      }
    const std::string suffix = std::to_string(set);
    proto.attributes["JOINTS_" + suffix] = buf.accessor(j4, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC4,
                                                        4, TINYGLTF_TARGET_ARRAY_BUFFER);
    proto.attributes["WEIGHTS_" + suffix] =
        buf.accessor(w4, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, 4, TINYGLTF_TARGET_ARRAY_BUFFER);
  }
}

// The mesh: one primitive per run of faces of one material (in face_order), sharing the
// attribute accessors of `proto`; indices through new_id into the split vertices (Fs: #F by 3
// split indices, ns of them), 32-bit when 16 cannot hold them.
void add_mesh(const RiggedModel& m, const tg::Primitive& proto, const std::vector<int>& face_order,
              const std::vector<int>& new_id, const MatrixX3i& Fs, int ns, BufferBuilder& buf, tg::Model& g) {
  const int nf = m.mesh.num_faces();
  const bool per_face_material = m.mesh.FM.size() == nf && nf > 0;
  tg::Mesh gmesh;
  gmesh.name = m.meta.name.empty() ? "mesh" : m.meta.name;
  const bool index32 = ns > 65535;  // 65535 is the primitive restart value of 16-bit indices
  for (int f0 = 0; f0 < nf;) {
    const int material = per_face_material ? m.mesh.FM[face_order[f0]] : (m.materials.empty() ? -1 : 0);
    int f1 = f0;
    while (f1 < nf && (!per_face_material || m.mesh.FM[face_order[f1]] == material)) ++f1;
    if (material >= static_cast<int>(m.materials.size())) throw InputError("face material index out of range");
    tg::Primitive p = proto;
    p.material = material;
    if (index32) {
      std::vector<std::uint32_t> idx;
      idx.reserve(3 * (f1 - f0));
      for (int i = f0; i < f1; ++i)
        for (int k = 0; k < 3; ++k) idx.push_back(static_cast<std::uint32_t>(new_id[Fs(face_order[i], k)]));
      p.indices = buf.accessor(idx, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, 1,
                               TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    } else {
      std::vector<std::uint16_t> idx;
      idx.reserve(3 * (f1 - f0));
      for (int i = f0; i < f1; ++i)
        for (int k = 0; k < 3; ++k) idx.push_back(static_cast<std::uint16_t>(new_id[Fs(face_order[i], k)]));
      p.indices = buf.accessor(idx, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_SCALAR, 1,
                               TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    }
    gmesh.primitives.push_back(std::move(p));
    f0 = f1;
  }
  g.meshes.push_back(std::move(gmesh));
}

// The joints as nodes 1 + j (rest transforms, labels and provenance in extras), children under
// their parents and roots in the scene, and the skin (node 0 is the mesh) with its inverse bind
// matrices.
void add_skeleton(const Skeleton& s, BufferBuilder& buf, tg::Model& g, tg::Scene& scene) {
  g.nodes[0].skin = 0;
  for (int j = 0; j < s.size(); ++j) {
    const Joint& jt = s.joints[j];
    tg::Node n;
    n.name = jt.name;
    if (!jt.rest.t.isZero(0.0)) n.translation = {jt.rest.t.x(), jt.rest.t.y(), jt.rest.t.z()};
    const Eigen::Quaterniond r = unit(jt.rest.r);
    if (r.x() != 0 || r.y() != 0 || r.z() != 0 || r.w() != 1) n.rotation = {r.x(), r.y(), r.z(), r.w()};
    if (!jt.rest.s.isOnes(0.0)) n.scale = {jt.rest.s.x(), jt.rest.s.y(), jt.rest.s.z()};
    if (!jt.label.empty() || !jt.source_model.empty()) {
      tg::Value::Object ex;
      if (!jt.label.empty()) ex["label"] = tg::Value(jt.label);
      if (!jt.source_model.empty()) ex["source_model"] = tg::Value(jt.source_model);
      if (!jt.source_joint.empty()) ex["source_joint"] = tg::Value(jt.source_joint);
      n.extras = tg::Value(std::move(ex));
    }
    g.nodes.push_back(std::move(n));
  }
  for (int j = 0; j < s.size(); ++j) {
    const int p = s.joints[j].parent;
    if (p >= 0) g.nodes[1 + p].children.push_back(1 + j);
    else scene.nodes.push_back(1 + j);
  }
  tg::Skin skin;
  skin.name = "skeleton";
  for (int j = 0; j < s.size(); ++j) skin.joints.push_back(1 + j);
  const auto roots = s.roots();
  if (roots.size() == 1) skin.skeleton = 1 + roots[0];
  std::vector<float> ib;
  ib.reserve(16 * s.size());
  for (const auto& jt : s.joints)
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) ib.push_back(r == 3 ? (c == 3 ? 1.0f : 0.0f) : static_cast<float>(jt.inverse_bind(r, c)));
  skin.inverseBindMatrices = buf.accessor(ib, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_MAT4, 16, 0);
  g.skins.push_back(std::move(skin));
}

// The clips and source clips as animations on the joint nodes (node 1 + j is joint j);
// identical key time lists share one accessor. A source clip is an ordinary animation marked with
// its source in extras: viewers can play it, and the reader sorts it back into source_clips.
void add_animations(const RiggedModel& m, BufferBuilder& buf, tg::Model& g) {
  const Skeleton& s = m.skeleton;
  std::map<std::vector<float>, int> time_accessor;
  auto times_of = [&](const std::vector<double>& t) {
    std::vector<float> f(t.size());
    for (size_t i = 0; i < t.size(); ++i) {
      f[i] = static_cast<float>(std::max(0.0, t[i]));
      // Keys closer than float resolution must stay strictly increasing.
      if (i && !(f[i] > f[i - 1])) f[i] = std::nextafter(f[i - 1], 1e30f);
    }
    auto it = time_accessor.find(f);
    if (it != time_accessor.end()) return it->second;
    const int a = buf.accessor(f, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, 1, 0, true);
    time_accessor.emplace(f, a);
    return a;
  };
  auto interpolation_name = [](Interpolation i) {
    return i == Interpolation::Step ? "STEP" : i == Interpolation::CubicSpline ? "CUBICSPLINE" : "LINEAR";
  };
  std::vector<std::pair<const Clip*, const std::string*>> all_clips;
  for (const Clip& clip : m.clips) all_clips.emplace_back(&clip, nullptr);
  for (const SourceClip& sc : m.source_clips) all_clips.emplace_back(&sc.clip, &sc.source);
  for (const auto& [clip_ptr, source] : all_clips) {
    const Clip& clip = *clip_ptr;
    tg::Animation a;
    a.name = source ? *source + ":" + clip.name : clip.name;
    if (source) {
      tg::Value::Object ex;
      ex["chimera_source"] = tg::Value(*source);
      ex["clip"] = tg::Value(clip.name);
      a.extras = tg::Value(std::move(ex));
    }
    auto add = [&](int joint, const char* path, int input, int output, Interpolation interp) {
      tg::AnimationSampler sm;
      sm.input = input;
      sm.output = output;
      sm.interpolation = interpolation_name(interp);
      a.samplers.push_back(sm);
      tg::AnimationChannel ch;
      ch.sampler = static_cast<int>(a.samplers.size()) - 1;
      ch.target_node = 1 + joint;
      ch.target_path = path;
      a.channels.push_back(ch);
    };
    for (const auto& ch : clip.channels) {
      if (ch.joint < 0 || ch.joint >= s.size()) continue;
      for (int which = 0; which < 2; ++which) {
        const Track<Eigen::Vector3d>& tr = which == 0 ? ch.translation : ch.scale;
        if (tr.empty()) continue;
        std::vector<float> out;
        out.reserve(3 * tr.values.size());
        for (const auto& v : tr.values)
          for (int d = 0; d < 3; ++d) out.push_back(static_cast<float>(v[d]));
        add(ch.joint, which == 0 ? "translation" : "scale", times_of(tr.times),
            buf.accessor(out, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, 3, 0), tr.interpolation);
      }
      if (!ch.rotation.empty()) {
        const auto& tr = ch.rotation;
        const bool cubic = tr.interpolation == Interpolation::CubicSpline;
        std::vector<float> out;
        out.reserve(4 * tr.values.size());
        for (size_t i = 0; i < tr.values.size(); ++i) {
          // Keyed values must be unit quaternions; spline tangents are free.
          const Eigen::Quaterniond q = cubic && i % 3 != 1 ? tr.values[i] : unit(tr.values[i]);
          out.insert(out.end(), {static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z()),
                                 static_cast<float>(q.w())});
        }
        add(ch.joint, "rotation", times_of(tr.times),
            buf.accessor(out, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, 4, 0), tr.interpolation);
      }
    }
    if (!a.channels.empty()) g.animations.push_back(std::move(a));  // glTF forbids empty animations
  }
}

tg::Model build(const RiggedModel& m, int max_influences, bool entry_record) {
  tg::Model g;
  BufferBuilder buf(g);
  const Mesh& mesh = m.mesh;
  const int nv = mesh.num_vertices(), nf = mesh.num_faces();
  const bool rigged = m.rigged();
  const bool has_uv = mesh.has_uv();
  if (rigged && m.skeleton.size() > 65535) throw InputError("more joints than 16-bit JOINTS_0 can index");

  // Normals per corner: the mesh's own, else area-weighted vertex normals.
  MatrixX3d normal_table;
  MatrixX3i normal_corner;
  if (mesh.has_normals()) {
    normal_table = mesh.N;
    normal_corner = mesh.FN;
  } else {
    normal_table = vertex_normals(mesh.V, mesh.F);
    normal_corner = mesh.F;
  }
  const MatrixX3d face_n = face_normals(mesh.V, mesh.F);

  // Corner tables often repeat equal values under different indices (a file read per corner);
  // equal values as written (float) count as one, so that only real seams split a vertex.
  auto canonical = [](const auto& table) {
    std::map<std::vector<float>, int> first;
    std::vector<int> out(table.rows());
    for (int i = 0; i < table.rows(); ++i) {
      std::vector<float> key(table.cols());
      for (int c = 0; c < table.cols(); ++c) key[c] = static_cast<float>(table(i, c));
      out[i] = first.emplace(std::move(key), i).first->second;
    }
    return out;
  };
  const std::vector<int> tc_canon = has_uv ? canonical(mesh.TC) : std::vector<int>{};
  const std::vector<int> n_canon = canonical(normal_table);

  // Split vertices, then order them by welded vertex (first corner seen first).
  std::unordered_map<Corner, int, CornerHash> split_of;
  std::vector<Corner> splits;
  std::vector<int> split_face;  // a face using the split, for a fallback normal
  std::vector<char> used(nv, 0);
  MatrixX3i Fs(nf, 3);
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const Corner c{mesh.F(f, k), has_uv ? tc_canon[mesh.FTC(f, k)] : -1, n_canon[normal_corner(f, k)]};
      auto [it, inserted] = split_of.emplace(c, static_cast<int>(splits.size()));
      if (inserted) {
        splits.push_back(c);
        split_face.push_back(f);
      }
      used[c.v] = 1;
      Fs(f, k) = it->second;
    }
  for (int v = 0; v < nv; ++v)
    if (!used[v]) {
      splits.push_back({v, -1, -1});  // kept so vertex indices survive the round trip
      split_face.push_back(-1);
    }
  std::vector<int> order(splits.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return splits[a].v < splits[b].v; });
  std::vector<int> new_id(splits.size());
  for (size_t i = 0; i < order.size(); ++i) new_id[order[i]] = static_cast<int>(i);
  const int ns = static_cast<int>(splits.size());

  std::vector<float> pos, nrm, uv, col;
  pos.reserve(3 * ns);
  nrm.reserve(3 * ns);
  for (int i = 0; i < ns; ++i) {
    const Corner& c = splits[order[i]];
    for (int d = 0; d < 3; ++d) pos.push_back(static_cast<float>(mesh.V(c.v, d)));
    Eigen::Vector3d n = c.n >= 0 ? Eigen::Vector3d(normal_table.row(c.n).transpose()) : Eigen::Vector3d::Zero();
    if (!(n.norm() > 1e-12) && split_face[order[i]] >= 0) n = face_n.row(split_face[order[i]]).transpose();
    if (!(n.norm() > 1e-12)) n = Eigen::Vector3d::UnitY();
    n.normalize();
    for (int d = 0; d < 3; ++d) nrm.push_back(static_cast<float>(n[d]));
    if (has_uv)
      for (int d = 0; d < 2; ++d) uv.push_back(c.t >= 0 ? static_cast<float>(mesh.TC(c.t, d)) : 0.0f);
    if (mesh.C.rows())
      for (int d = 0; d < 4; ++d) col.push_back(static_cast<float>(std::clamp(mesh.C(c.v, d), 0.0, 1.0)));
  }

  tg::Primitive proto;
  proto.mode = TINYGLTF_MODE_TRIANGLES;
  proto.attributes["POSITION"] =
      buf.accessor(pos, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, 3, TINYGLTF_TARGET_ARRAY_BUFFER, true);
  proto.attributes["NORMAL"] =
      buf.accessor(nrm, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, 3, TINYGLTF_TARGET_ARRAY_BUFFER);
  if (has_uv)
    proto.attributes["TEXCOORD_0"] =
        buf.accessor(uv, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, 2, TINYGLTF_TARGET_ARRAY_BUFFER);
  if (!col.empty())
    proto.attributes["COLOR_0"] =
        buf.accessor(col, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, 4, TINYGLTF_TARGET_ARRAY_BUFFER);

  if (rigged) add_skin_attributes(m.weights, max_influences, splits, order, buf, proto);

  // Faces grouped by material, in their order within each group; remembered for the part lists.
  std::vector<int> face_order(nf);
  std::iota(face_order.begin(), face_order.end(), 0);
  const bool per_face_material = mesh.FM.size() == nf && nf > 0;
  if (per_face_material)
    std::stable_sort(face_order.begin(), face_order.end(), [&](int a, int b) { return mesh.FM[a] < mesh.FM[b]; });
  std::vector<int> face_new(nf);
  for (int i = 0; i < nf; ++i) face_new[face_order[i]] = i;

  add_materials(m, has_uv, buf, g);

  add_mesh(m, proto, face_order, new_id, Fs, ns, buf, g);

  // Nodes: 0 is the mesh, 1 + j is joint j.
  tg::Scene scene;
  tg::Node mesh_node;
  mesh_node.name = g.meshes[0].name;
  mesh_node.mesh = 0;
  g.nodes.push_back(mesh_node);
  scene.nodes.push_back(0);
  const Skeleton& s = m.skeleton;
  if (rigged) {
    add_skeleton(s, buf, g, scene);

    add_animations(m, buf, g);
  }

  // Metadata; part faces follow the material grouping above.
  Metadata meta = m.meta;
  if (!entry_record) meta.entry.reset();  // only a repository's own entry files carry it
  for (auto& p : meta.parts)
    for (int& f : p.faces)
      if (f >= 0 && f < nf) f = face_new[f];
  tg::Value::Object ex;
  ex["chimera"] = to_value(metadata_to_json(meta));
  scene.extras = tg::Value(std::move(ex));
  g.scenes.push_back(std::move(scene));
  g.defaultScene = 0;

  buf.finish();
  g.asset.version = "2.0";
  g.asset.generator = "chimera";
  return g;
}

}  // namespace

Status write_glb(const RiggedModel& m, const fs::path& path, int max_influences, bool binary, bool entry_record) {
  if (max_influences < 1 || max_influences > kMaxSlots)
    return bad_input(path.string(), "max influences must be between 1 and 8, not " + std::to_string(max_influences));
  if (auto e = validate_model(m); !e.empty()) return bad_input(path.string(), "cannot write an invalid model: " + e);
  auto built = guard(path.string(), [&]() { return build(m, max_influences, entry_record); });
  if (!built) return built.error();
  const tg::Model& g = built.value();
  return write_via_temporary(path, [&](const fs::path& tmp) -> Status {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return internal_error(path.string(), std::string("cannot create file: ") + std::strerror(errno));
    tg::TinyGLTF writer;
    if (!writer.WriteGltfSceneToStream(&g, out, !binary, binary))
      return internal_error(path.string(), "tinygltf could not serialize the model");
    out.close();
    if (!out) return internal_error(path.string(), "write failed (disk full?)");
    return Status();
  });
}

}  // namespace chimera::io
