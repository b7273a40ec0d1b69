// SPDX-License-Identifier: GPL-3.0-or-later
// Reading FBX, COLLADA, DirectX .x, OBJ, PLY, STL (and the rest assimp knows) into a RiggedModel.
//
// Conventions. Model space is assimp's world space (the root node's frame), after converting FBX's
// declared axes to +Y up. Static meshes have their node's world transform baked in. For a skinned
// mesh on node M, assimp's aiBone::mOffsetMatrix O maps mesh space to bone space, so our
// inverse bind (model space -> joint space) is O * M^-1, and the vertices are stored as M * p: then
// G * IB * V = G * O * p, exactly the pose assimp's own skinning gives. Meshes without bones in a
// rigged file, and vertices no bone weights, follow the nearest joint above their node rigidly.
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <zlib.h>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <unordered_map>

#include "chimera/core/file.hpp"
#include "chimera/io/formats.hpp"

namespace chimera::io {

namespace fs = std::filesystem;

namespace {

Eigen::Matrix4d to_eigen(const aiMatrix4x4& a) {
  Eigen::Matrix4d m;
  m << a.a1, a.a2, a.a3, a.a4, a.b1, a.b2, a.b3, a.b4, a.c1, a.c2, a.c3, a.c4, a.d1, a.d2, a.d3, a.d4;
  return m;
}

std::string one_line(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  while (!s.empty() && (s.back() == ' ' || s.back() == '.')) s.pop_back();
  return s;
}

Eigen::Matrix4d world_transform(const aiNode* n) {
  Eigen::Matrix4d w = Eigen::Matrix4d::Identity();
  for (; n; n = n->mParent) w = to_eigen(n->mTransformation) * w;
  return w;
}

// FBX declares its axes in metadata instead of converting them; this maps its up axis to +Y.
Eigen::Matrix4d fbx_axis_conversion(const aiScene* scene) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  const aiMetadata* md = scene->mMetaData;
  if (!md) return m;
  int up = 1, up_sign = 1, front = 2, front_sign = 1, coord = 0, coord_sign = 1;
  if (!md->Get("UpAxis", up)) return m;
  md->Get("UpAxisSign", up_sign);
  md->Get("FrontAxis", front);
  md->Get("FrontAxisSign", front_sign);
  md->Get("CoordAxis", coord);
  md->Get("CoordAxisSign", coord_sign);
  if (up < 0 || up > 2 || front < 0 || front > 2 || coord < 0 || coord > 2 || up == front || up == coord ||
      front == coord)
    return m;
  Eigen::Matrix3d r = Eigen::Matrix3d::Zero();
  r(0, coord) = coord_sign < 0 ? -1 : 1;
  r(1, up) = up_sign < 0 ? -1 : 1;
  r(2, front) = front_sign < 0 ? -1 : 1;
  // A left-handed declaration would mirror the model; keep the handedness and only fix "up".
  if (r.determinant() < 0) r.row(2) *= -1;
  m.topLeftCorner<3, 3>() = r;
  return m;
}

// ---------------------------------------------------------------------------------------------
// Images

std::string mime_of(const std::uint8_t* p, size_t n) {
  static const std::uint8_t png[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (n >= 8 && std::equal(p, p + 8, png)) return "image/png";
  if (n >= 3 && p[0] == 0xFF && p[1] == 0xD8 && p[2] == 0xFF) return "image/jpeg";
  return "";
}

void put_u32(std::string& s, std::uint32_t v) {
  for (int k = 3; k >= 0; --k) s.push_back(static_cast<char>((v >> (8 * k)) & 0xFF));
}

void put_chunk(std::string& out, const char* type, const std::string& data) {
  put_u32(out, static_cast<std::uint32_t>(data.size()));
  std::string body = std::string(type, 4) + data;
  out += body;
  put_u32(out, static_cast<std::uint32_t>(
                   crc32(0L, reinterpret_cast<const Bytef*>(body.data()), static_cast<uInt>(body.size()))));
}

// Uncompressed embedded textures (BGRA texels) become PNG, since Image keeps encoded files only.
std::vector<std::uint8_t> encode_png(const aiTexture& t) {
  const unsigned w = t.mWidth, h = t.mHeight;
  std::string raw;
  raw.reserve(static_cast<size_t>(h) * (4 * w + 1));
  for (unsigned y = 0; y < h; ++y) {
    raw.push_back(0);  // filter: none
    for (unsigned x = 0; x < w; ++x) {
      const aiTexel& p = t.pcData[static_cast<size_t>(y) * w + x];
      raw.push_back(static_cast<char>(p.r));
      raw.push_back(static_cast<char>(p.g));
      raw.push_back(static_cast<char>(p.b));
      raw.push_back(static_cast<char>(p.a));
    }
  }
  uLongf zlen = compressBound(static_cast<uLong>(raw.size()));
  std::string z(zlen, '\0');
  if (compress(reinterpret_cast<Bytef*>(z.data()), &zlen, reinterpret_cast<const Bytef*>(raw.data()),
               static_cast<uLong>(raw.size())) != Z_OK)
    return {};
  z.resize(zlen);
  std::string ihdr;
  put_u32(ihdr, w);
  put_u32(ihdr, h);
  ihdr += std::string("\x08\x06\x00\x00\x00", 5);  // 8-bit RGBA, deflate, no filter, no interlace
  std::string out("\x89PNG\r\n\x1a\n", 8);
  put_chunk(out, "IHDR", ihdr);
  put_chunk(out, "IDAT", z);
  put_chunk(out, "IEND", "");
  return {out.begin(), out.end()};
}

// Images referenced by the materials: embedded ones, or PNG/JPEG files beside the model.
class ImageTable {
 public:
  ImageTable(const aiScene* s, fs::path dir, std::vector<Image>& images) : s_(s), dir_(std::move(dir)), images_(images) {}

  int find(const std::string& ref) {
    if (ref.empty()) return -1;
    if (auto it = index_.find(ref); it != index_.end()) return it->second;
    Image img;
    if (const aiTexture* t = s_->GetEmbeddedTexture(ref.c_str())) {
      if (t->mHeight == 0) {
        const auto* p = reinterpret_cast<const std::uint8_t*>(t->pcData);
        img.bytes.assign(p, p + t->mWidth);
      } else if (t->mWidth > 0 && t->mWidth <= 16384 && t->mHeight <= 16384) {
        img.bytes = encode_png(*t);
      }
      img.name = t->mFilename.length ? t->mFilename.C_Str() : ref;
    } else if (ref[0] != '*') {
      img.bytes = read_beside(ref);
      img.name = ref;
    }
    img.mime_type = mime_of(img.bytes.data(), img.bytes.size());
    int id = -1;
    if (!img.mime_type.empty()) {
      img.name = fs::path(img.name).filename().string();
      id = static_cast<int>(images_.size());
      images_.push_back(std::move(img));
    }
    index_[ref] = id;
    return id;
  }

 private:
  std::vector<std::uint8_t> read_beside(std::string ref) const {
    std::replace(ref.begin(), ref.end(), '\\', '/');
    for (const fs::path& p : {dir_ / ref, dir_ / fs::path(ref).filename()}) {
      std::error_code ec;
      if (!fs::is_regular_file(p, ec)) continue;
      if (auto r = read_file_bytes(p); r.ok()) return std::move(r.value());
    }
    return {};
  }

  const aiScene* s_;
  fs::path dir_;
  std::vector<Image>& images_;
  std::map<std::string, int> index_;
};

std::vector<Material> read_materials(const aiScene* s, ImageTable& images) {
  std::vector<Material> out;
  for (unsigned i = 0; i < s->mNumMaterials; ++i) {
    const aiMaterial* am = s->mMaterials[i];
    Material m;
    aiString name;
    if (am->Get(AI_MATKEY_NAME, name) == AI_SUCCESS) m.name = name.C_Str();
    aiColor4D c;
    if (am->Get(AI_MATKEY_BASE_COLOR, c) == AI_SUCCESS || am->Get(AI_MATKEY_COLOR_DIFFUSE, c) == AI_SUCCESS)
      m.base_color = Eigen::Vector4d(c.r, c.g, c.b, c.a);
    ai_real opacity = 1;
    if (am->Get(AI_MATKEY_OPACITY, opacity) == AI_SUCCESS && opacity >= 0 && opacity < 1)
      m.base_color[3] = opacity;
    m.base_color = m.base_color.cwiseMax(0.0).cwiseMin(1.0);
    if (!m.base_color.allFinite()) m.base_color = Eigen::Vector4d::Ones();
    ai_real f = 0;
    if (am->Get(AI_MATKEY_METALLIC_FACTOR, f) == AI_SUCCESS && std::isfinite(f)) m.metallic = std::clamp<double>(f, 0, 1);
    if (am->Get(AI_MATKEY_ROUGHNESS_FACTOR, f) == AI_SUCCESS && std::isfinite(f)) m.roughness = std::clamp<double>(f, 0, 1);
    int two_sided = 0;
    if (am->Get(AI_MATKEY_TWOSIDED, two_sided) == AI_SUCCESS) m.double_sided = two_sided != 0;
    aiString tex;
    for (aiTextureType type : {aiTextureType_BASE_COLOR, aiTextureType_DIFFUSE})
      if (am->GetTexture(type, 0, &tex) == AI_SUCCESS) {
        m.base_color_image = images.find(tex.C_Str());
        if (m.base_color_image >= 0) break;
      }
    out.push_back(std::move(m));
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Skeleton

struct SkeletonBuild {
  Skeleton skeleton;
  std::unordered_map<const aiNode*, int> joint_of_node;
  std::map<std::string, int> joint_of_name;  // first node of each name, for bones and channels
  Eigen::Matrix4d root_parent = Eigen::Matrix4d::Identity();  // world transform above the top joint
};

// Joints are the bone nodes plus the ancestors needed to connect them into one tree, in
// depth-first (parents first) order.
SkeletonBuild build_skeleton(const aiScene* s, const Eigen::Matrix4d& axes) {
  SkeletonBuild b;
  std::set<std::string> bone_names;
  for (unsigned i = 0; i < s->mNumMeshes; ++i)
    for (unsigned k = 0; k < s->mMeshes[i]->mNumBones; ++k) bone_names.insert(s->mMeshes[i]->mBones[k]->mName.C_Str());
  if (bone_names.empty()) return b;

  std::vector<const aiNode*> bone_nodes;
  std::set<std::string> seen;
  std::function<void(const aiNode*)> collect = [&](const aiNode* n) {
    const std::string name = n->mName.C_Str();
    if (bone_names.count(name) && seen.insert(name).second) bone_nodes.push_back(n);
    for (unsigned c = 0; c < n->mNumChildren; ++c) collect(n->mChildren[c]);
  };
  collect(s->mRootNode);

  std::set<const aiNode*> keep;
  if (!bone_nodes.empty()) {
    // Lowest common ancestor of all bone nodes: the top of the joint tree.
    auto chain = [](const aiNode* n) {
      std::vector<const aiNode*> c;
      for (; n; n = n->mParent) c.push_back(n);
      std::reverse(c.begin(), c.end());
      return c;
    };
    std::vector<const aiNode*> top = chain(bone_nodes[0]);
    for (const aiNode* n : bone_nodes) {
      const auto c = chain(n);
      size_t k = 0;
      while (k < top.size() && k < c.size() && top[k] == c[k]) ++k;
      top.resize(k);
    }
    const aiNode* lca = top.empty() ? nullptr : top.back();
    for (const aiNode* n : bone_nodes)
      for (const aiNode* a = n; a && a != lca; a = a->mParent) keep.insert(a);
    if (lca) keep.insert(lca);
  }

  std::function<void(const aiNode*, int)> emit = [&](const aiNode* n, int parent) {
    int here = parent;
    if (keep.count(n)) {
      Joint j;
      j.name = n->mName.C_Str();
      j.parent = parent;
      Eigen::Matrix4d local = to_eigen(n->mTransformation);
      if (parent < 0) {
        b.root_parent = axes * world_transform(n->mParent);
        local = b.root_parent * local;
      }
      j.rest = Trs::from_matrix(local);
      here = b.skeleton.size();
      b.joint_of_node[n] = here;
      b.joint_of_name.emplace(j.name, here);
      b.skeleton.joints.push_back(std::move(j));
    }
    for (unsigned c = 0; c < n->mNumChildren; ++c) emit(n->mChildren[c], here);
  };
  emit(s->mRootNode, -1);

  // Bones without a node: free roots whose rest pose is their bind pose.
  for (const auto& name : bone_names)
    if (!b.joint_of_name.count(name)) {
      Joint j;
      j.name = name;
      b.joint_of_name.emplace(name, b.skeleton.size());
      b.skeleton.joints.push_back(std::move(j));
    }

  // Names must be unique: suffix repeats (channels and bones resolve to the first of a name).
  std::set<std::string> names;
  for (auto& j : b.skeleton.joints) {
    const std::string base = j.name.empty() ? "joint" : j.name;
    std::string n = base;
    for (int k = 2; !names.insert(n).second; ++k) n = base + "." + std::to_string(k);
    j.name = n;
  }
  // Until a bone sets it, a joint's inverse bind is its rest pose's.
  rebind_to_rest(b.skeleton);
  return b;
}

int nearest_joint(const SkeletonBuild& b, const aiNode* n) {
  for (; n; n = n->mParent)
    if (auto it = b.joint_of_node.find(n); it != b.joint_of_node.end()) return it->second;
  return b.skeleton.roots().empty() ? 0 : b.skeleton.roots()[0];
}

// ---------------------------------------------------------------------------------------------
// Meshes

struct MeshBuild {
  Mesh mesh;
  std::vector<std::vector<Influence>> influences;
};

void append_instance(MeshBuild& out, const aiMesh* am, const Eigen::Matrix4d& world, SkeletonBuild* sk,
                     std::vector<bool>& bound, int fallback_joint) {
  const int nv = static_cast<int>(am->mNumVertices);
  std::vector<int> tris;
  for (unsigned f = 0; f < am->mNumFaces; ++f) {
    const aiFace& face = am->mFaces[f];
    if (face.mNumIndices != 3) continue;  // points and lines left over by SortByPType
    for (int c = 0; c < 3; ++c) {
      if (face.mIndices[c] >= am->mNumVertices) throw InputError("face index out of range in mesh '" + std::string(am->mName.C_Str()) + "'");
      tris.push_back(static_cast<int>(face.mIndices[c]));
    }
  }
  const int nf = static_cast<int>(tris.size() / 3);
  if (nf == 0 || nv == 0) return;

  const Eigen::Matrix3d A = world.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = world.topRightCorner<3, 1>();
  const Eigen::Matrix3d normal_matrix = A.inverse().transpose();
  const bool mirrored = A.determinant() < 0;  // keeps faces counter-clockwise from outside

  Mesh m;
  m.V.resize(nv, 3);
  for (int v = 0; v < nv; ++v) {
    const aiVector3D& p = am->mVertices[v];
    m.V.row(v) = (A * Eigen::Vector3d(p.x, p.y, p.z) + t).transpose();
  }
  if (!m.V.allFinite()) throw InputError("non-finite (NaN or Inf) vertex coordinates in mesh '" + std::string(am->mName.C_Str()) + "'");
  m.F.resize(nf, 3);
  for (int f = 0; f < nf; ++f) {
    m.F.row(f) << tris[3 * f], tris[3 * f + 1], tris[3 * f + 2];
    if (mirrored) std::swap(m.F(f, 1), m.F(f, 2));
  }
  if (am->HasNormals()) {
    m.N.resize(nv, 3);
    for (int v = 0; v < nv; ++v) {
      const aiVector3D& n = am->mNormals[v];
      Eigen::Vector3d w = normal_matrix * Eigen::Vector3d(n.x, n.y, n.z);
      const double len = w.norm();
      m.N.row(v) = (len > 0 && std::isfinite(len) ? Eigen::Vector3d(w / len) : Eigen::Vector3d::UnitY()).transpose();
    }
    m.FN = m.F;
  }
  if (am->HasTextureCoords(0)) {
    m.TC.resize(nv, 2);
    for (int v = 0; v < nv; ++v) m.TC.row(v) << am->mTextureCoords[0][v].x, 1.0 - am->mTextureCoords[0][v].y;
    if (!m.TC.allFinite()) m.TC.setZero();
    m.FTC = m.F;
  }
  if (am->HasVertexColors(0)) {
    m.C.resize(nv, 4);
    for (int v = 0; v < nv; ++v) {
      const aiColor4D& c = am->mColors[0][v];
      m.C.row(v) << c.r, c.g, c.b, c.a;
    }
    for (int k = 0; k < m.C.size(); ++k) {
      double& x = m.C.data()[k];
      x = std::isfinite(x) ? std::clamp(x, 0.0, 1.0) : 1.0;
    }
  }
  m.FM = Eigen::VectorXi::Constant(nf, static_cast<int>(am->mMaterialIndex));

  const int base = out.mesh.num_vertices();
  if (base == 0)
    out.mesh = std::move(m);
  else
    append_mesh(out.mesh, m);
  if (!sk) return;

  out.influences.resize(out.mesh.num_vertices());
  const Eigen::Matrix4d world_inv = world.inverse();
  for (unsigned k = 0; k < am->mNumBones; ++k) {
    const aiBone* bone = am->mBones[k];
    const auto it = sk->joint_of_name.find(bone->mName.C_Str());
    if (it == sk->joint_of_name.end()) continue;
    const int j = it->second;
    if (!bound[j]) {
      const Eigen::Matrix4d ib = to_eigen(bone->mOffsetMatrix) * world_inv;
      if (ib.allFinite()) {
        sk->skeleton.joints[j].inverse_bind = ib;
        bound[j] = true;
      }
    }
    for (unsigned w = 0; w < bone->mNumWeights; ++w) {
      const aiVertexWeight& vw = bone->mWeights[w];
      if (vw.mVertexId >= am->mNumVertices) throw InputError("bone '" + std::string(bone->mName.C_Str()) + "' weights a vertex out of range");
      if (std::isfinite(vw.mWeight) && vw.mWeight > 0) out.influences[base + vw.mVertexId].push_back({j, vw.mWeight});
    }
  }
  // Vertices no bone moves follow their node rigidly (the nearest joint above it).
  for (int v = base; v < out.mesh.num_vertices(); ++v)
    if (out.influences[v].empty()) out.influences[v].push_back({fallback_joint, 1.0});
}

// ---------------------------------------------------------------------------------------------
// Animations

double seconds(double ticks, double ticks_per_second) { return ticks / ticks_per_second; }

template <class Key, class T, class Convert>
Track<T> read_track(const Key* keys, unsigned n, double tps, Convert convert) {
  Track<T> tr;
  tr.interpolation = Interpolation::Linear;
  for (unsigned k = 0; k < n; ++k) {
    const double time = seconds(keys[k].mTime, tps);
    if (!std::isfinite(time)) continue;
    // Equal or decreasing times (seen in some exporters) would break sampling: keep the first.
    if (!tr.times.empty() && !(time > tr.times.back())) continue;
    tr.times.push_back(time);
    tr.values.push_back(convert(keys[k].mValue));
  }
  return tr;
}

bool is_similarity(const Eigen::Matrix4d& P, double& scale, Eigen::Matrix3d& R) {
  const Eigen::Matrix3d A = P.topLeftCorner<3, 3>();
  const double det = A.determinant();
  if (!(det > 0)) return false;
  scale = std::cbrt(det);
  R = A / scale;
  return (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-6 && P.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1));
}

// Root-joint keys are local to the root's parent node, which is not a joint: fold its world
// transform P into them, so the keys are in model space like the root's rest transform.
void fold_parent_into_root_channel(JointAnimation& ch, const Eigen::Matrix4d& P) {
  if (P.isIdentity(1e-12)) return;
  double sc = 1;
  Eigen::Matrix3d R;
  if (is_similarity(P, sc, R)) {
    const Eigen::Quaterniond q(R);
    const Eigen::Vector3d p = P.topRightCorner<3, 1>();
    for (auto& v : ch.translation.values) v = sc * R * v + p;
    for (auto& r : ch.rotation.values) r = (q * r).normalized();
    for (auto& s : ch.scale.values) s *= sc;
    return;
  }
  // General affine parent: resample all three tracks at the union of their key times.
  std::set<double> times(ch.translation.times.begin(), ch.translation.times.end());
  times.insert(ch.rotation.times.begin(), ch.rotation.times.end());
  times.insert(ch.scale.times.begin(), ch.scale.times.end());
  JointAnimation out;
  out.joint = ch.joint;
  for (double t : times) {
    Trs l;
    l.t = sample(ch.translation, t, Eigen::Vector3d::Zero());
    l.r = sample(ch.rotation, t, Eigen::Quaterniond::Identity());
    l.s = sample(ch.scale, t, Eigen::Vector3d::Ones());
    const Trs g = Trs::from_matrix(P * l.matrix());
    out.translation.times.push_back(t);
    out.translation.values.push_back(g.t);
    out.rotation.times.push_back(t);
    out.rotation.values.push_back(g.r);
    out.scale.times.push_back(t);
    out.scale.values.push_back(g.s);
  }
  ch = std::move(out);
}

std::vector<Clip> read_clips(const aiScene* s, const SkeletonBuild& b) {
  std::vector<Clip> clips;
  std::set<std::string> names;
  for (unsigned a = 0; a < s->mNumAnimations; ++a) {
    const aiAnimation* an = s->mAnimations[a];
    const double tps = an->mTicksPerSecond > 0 && std::isfinite(an->mTicksPerSecond) ? an->mTicksPerSecond : 25.0;
    Clip clip;
    std::string name = an->mName.length ? an->mName.C_Str() : "clip" + std::to_string(a);
    // assimp names FBX takes "Armature|Walk": keep the take's own name.
    if (auto bar = name.rfind('|'); bar != std::string::npos && bar + 1 < name.size()) name = name.substr(bar + 1);
    // Its COLLADA reader prefixes a top-level <animation> with its own name: "Walk_Walk".
    if (const size_t h = name.size() / 2; name.size() % 2 == 1 && name[h] == '_' && name.compare(0, h, name, h + 1, h) == 0)
      name = name.substr(0, h);
    clip.name = name;
    for (int k = 2; !names.insert(clip.name).second; ++k) clip.name = name + "." + std::to_string(k);

    std::set<int> animated;
    double earliest = 0;
    for (unsigned c = 0; c < an->mNumChannels; ++c) {
      const aiNodeAnim* na = an->mChannels[c];
      const auto it = b.joint_of_name.find(na->mNodeName.C_Str());
      if (it == b.joint_of_name.end() || !animated.insert(it->second).second) continue;
      JointAnimation ch;
      ch.joint = it->second;
      ch.translation = read_track<aiVectorKey, Eigen::Vector3d>(
          na->mPositionKeys, na->mNumPositionKeys, tps, [](const aiVector3D& v) { return Eigen::Vector3d(v.x, v.y, v.z); });
      ch.rotation = read_track<aiQuatKey, Eigen::Quaterniond>(
          na->mRotationKeys, na->mNumRotationKeys, tps,
          [](const aiQuaternion& q) { return Eigen::Quaterniond(q.w, q.x, q.y, q.z).normalized(); });
      ch.scale = read_track<aiVectorKey, Eigen::Vector3d>(
          na->mScalingKeys, na->mNumScalingKeys, tps, [](const aiVector3D& v) { return Eigen::Vector3d(v.x, v.y, v.z); });
      if (ch.translation.empty() && ch.rotation.empty() && ch.scale.empty()) continue;
      if (b.skeleton.joints[ch.joint].parent < 0) fold_parent_into_root_channel(ch, b.root_parent);
      for (const auto* ts : {&ch.translation.times, &ch.rotation.times, &ch.scale.times})
        if (!ts->empty()) earliest = std::min(earliest, ts->front());
      clip.channels.push_back(std::move(ch));
    }
    // Clips start at t = 0 here; some files key from negative times.
    if (earliest < 0)
      for (auto& ch : clip.channels)
        for (auto* ts : {&ch.translation.times, &ch.rotation.times, &ch.scale.times})
          for (double& t : *ts) t -= earliest;
    if (!clip.channels.empty()) clips.push_back(std::move(clip));
  }
  return clips;
}

// ---------------------------------------------------------------------------------------------

RiggedModel convert_scene(const aiScene* s, const fs::path& path) {
  const std::string file = path.string();
  if (!s->mRootNode) throw InputError("the file has no scene graph (not a model, or an empty scene)");
  const Eigen::Matrix4d axes = fbx_axis_conversion(s);

  RiggedModel model;
  ImageTable images(s, path.parent_path(), model.images);
  model.materials = read_materials(s, images);

  SkeletonBuild sk = build_skeleton(s, axes);
  const bool rigged = !sk.skeleton.empty();
  std::vector<bool> bound(sk.skeleton.size(), false);

  MeshBuild mb;
  std::function<void(const aiNode*, const Eigen::Matrix4d&)> visit = [&](const aiNode* n, const Eigen::Matrix4d& parent) {
    const Eigen::Matrix4d world = parent * to_eigen(n->mTransformation);
    for (unsigned i = 0; i < n->mNumMeshes; ++i) {
      if (n->mMeshes[i] >= s->mNumMeshes) throw InputError("node '" + std::string(n->mName.C_Str()) + "' references a missing mesh");
      append_instance(mb, s->mMeshes[n->mMeshes[i]], world, rigged ? &sk : nullptr, bound,
                      rigged ? nearest_joint(sk, n) : 0);
    }
    for (unsigned c = 0; c < n->mNumChildren; ++c) visit(n->mChildren[c], world);
  };
  visit(s->mRootNode, axes);
  if (mb.mesh.num_faces() == 0)
    throw InputError(s->mNumMeshes == 0 ? "no meshes in the file (not a model, or an empty scene)"
                                        : "no triangles in the file (only points or lines)");
  if (!mb.mesh.V.allFinite()) throw InputError("non-finite (NaN or Inf) vertex coordinates");
  // append_mesh fills FM for meshes without one; clamp to the material table (always >= 1 in assimp).
  if (model.materials.empty()) model.materials.emplace_back();
  for (int f = 0; f < mb.mesh.FM.size(); ++f)
    if (mb.mesh.FM[f] < 0 || mb.mesh.FM[f] >= static_cast<int>(model.materials.size())) mb.mesh.FM[f] = 0;
  model.mesh = std::move(mb.mesh);

  if (rigged) {
    model.weights = make_weights(model.mesh.num_vertices(), sk.skeleton.size(), mb.influences);
    normalize_weights(model.weights);
    model.clips = read_clips(s, sk);
    model.skeleton = std::move(sk.skeleton);
  }

  model.meta.source_file = file;
  model.meta.name = path.stem().string();
  if (s->mMetaData) {
    // FBX states its unit as centimetres per unit.
    double cm = 0;
    float cmf = 0;
    if (s->mMetaData->Get("UnitScaleFactor", cm) && cm > 0 && std::isfinite(cm))
      model.meta.metres_per_unit = cm / 100.0;
    else if (s->mMetaData->Get("UnitScaleFactor", cmf) && cmf > 0 && std::isfinite(cmf))
      model.meta.metres_per_unit = cmf / 100.0;
  }
  return model;
}

// Some files make assimp's readers return an empty model or never return; this catches them
// from the file's head with a clear message first.
void reject_unreadable_head(const fs::path& path, const std::string& ext) {
  std::ifstream in(path, std::ios::binary);
  std::string head(ext == "ply" ? 1 << 20 : 4096, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<size_t>(in.gcount()));
  if (ext == "obj") {
    // The first statement of an OBJ file is a keyword or a comment.
    const size_t b = head.find_first_not_of(" \t\r\n", head.rfind("\xEF\xBB\xBF", 0) == 0 ? 3 : 0);
    bool keyword = b == std::string::npos;  // blank: the empty-scene check reports it
    for (const char* k : {"v ", "v\t", "vt", "vn", "vp", "f ", "f\t", "fo ", "o ", "g ", "s ", "l ", "p ", "#", "mtllib",
                          "usemtl", "mg ", "cstype", "deg ", "curv", "surf", "call ", "maplib", "usemap", "\\"})
      if (b != std::string::npos && head.compare(b, std::strlen(k), k) == 0) keyword = true;
    if (!keyword) throw InputError("not an OBJ model (no OBJ statement at the start of the file)");
  }
  // assimp 5.2 loops forever on a PLY header without its end.
  if (ext == "ply" && (head.rfind("ply", 0) == 0 || head.rfind("PLY", 0) == 0) && head.find("end_header") == std::string::npos)
    throw InputError("truncated PLY header (no end_header)");
}

// Empty string when some face of the scene has three or more corners; else why not.
std::string lacks_triangles(const aiScene* s) {
  bool any_face = false;
  for (unsigned i = 0; i < s->mNumMeshes; ++i) {
    const aiMesh* m = s->mMeshes[i];
    if (!m || !m->mFaces) continue;
    for (unsigned f = 0; f < m->mNumFaces; ++f) {
      if (m->mFaces[f].mNumIndices >= 3) return "";
      any_face = true;
    }
  }
  return any_face ? "no triangles in the file (only points or lines)" : "no triangles in the file (an empty model, or not a model)";
}

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

Result<RiggedModel> read_with_assimp(const fs::path& path) {
  return guard(path.string(), [&]() -> RiggedModel {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) throw InputError("no such file");
    reject_unreadable_head(path, lower_extension(path));
    Assimp::Importer importer;
    importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
    // Pivot helper nodes ("$AssimpFbx$") would become joints; fold them into their bones instead.
    importer.SetPropertyBool(AI_CONFIG_IMPORT_FBX_PRESERVE_PIVOTS, false);
    // Read first and post-process after, so that an empty scene gets our message rather than the
    // validator's.
    const std::string ext = lower_extension(path);
    const aiScene* scene = importer.ReadFile(path.string(), 0);
    if (!scene) {
      const std::string msg = one_line(importer.GetErrorString());
      throw InputError("not a valid " + (ext.empty() ? std::string("model") : upper(ext)) + " file" +
                       (msg.empty() ? std::string() : " (" + msg + ")"));
    }
    if (scene->mNumMeshes == 0 || !scene->mMeshes) throw InputError("no meshes in the file (not a model, or an empty scene)");
    if (auto why = lacks_triangles(scene); !why.empty()) throw InputError(why);
    scene = importer.ApplyPostProcessing(aiProcess_ValidateDataStructure | aiProcess_Triangulate |
                                         aiProcess_JoinIdenticalVertices | aiProcess_SortByPType);
    if (!scene) throw InputError("invalid model data: " + one_line(importer.GetErrorString()));
    return convert_scene(scene, path);
  });
}

}  // namespace chimera::io
