// SPDX-License-Identifier: GPL-3.0-or-later
// Inter-Quake Model v2 reader (mesh, joints, skin weights, clips) and the Cube 2 .cfg files that
// name a model's textures and its animation-only IQM files.
//
// assimp's IQM importer drops joints, weights and clips, hence this reader. Layout per the IQM
// developer kit's iqm.txt / iqm.h. Every offset and count is checked against the file size before
// it is read, so a truncated or lying header is a one-line error, never an out-of-bounds read.
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "chimera/core/file.hpp"
#include "chimera/core/similarity.hpp"
#include "chimera/io/cube2_config.hpp"
#include "chimera/io/formats.hpp"

namespace chimera::io {

namespace fs = std::filesystem;

namespace {

constexpr char kMagic[16] = "INTERQUAKEMODEL";  // with its terminating NUL: 16 bytes
constexpr std::uint64_t kHeaderSize = 16 + 27 * 4;
constexpr double kDefaultFps = 24.0;  // Blender's default scene rate, for anims that store 0
constexpr std::uint64_t kMaxKeys = 50'000'000;  // frames x poses of one anim

enum VertexArrayType : std::uint32_t {
  IQM_POSITION = 0, IQM_TEXCOORD = 1, IQM_NORMAL = 2, IQM_TANGENT = 3,
  IQM_BLENDINDEXES = 4, IQM_BLENDWEIGHTS = 5, IQM_COLOR = 6,
};
enum VertexArrayFormat : std::uint32_t {
  IQM_BYTE = 0, IQM_UBYTE = 1, IQM_SHORT = 2, IQM_USHORT = 3, IQM_INT = 4, IQM_UINT = 5,
  IQM_HALF = 6, IQM_FLOAT = 7, IQM_DOUBLE = 8,
};

struct Header {
  std::uint32_t version, filesize, flags;
  std::uint32_t num_text, ofs_text;
  std::uint32_t num_meshes, ofs_meshes;
  std::uint32_t num_vertexarrays, num_vertexes, ofs_vertexarrays;
  std::uint32_t num_triangles, ofs_triangles, ofs_adjacency;
  std::uint32_t num_joints, ofs_joints;
  std::uint32_t num_poses, ofs_poses;
  std::uint32_t num_anims, ofs_anims;
  std::uint32_t num_frames, num_framechannels, ofs_frames, ofs_bounds;
  std::uint32_t num_comment, ofs_comment;
  std::uint32_t num_extensions, ofs_extensions;
};
static_assert(sizeof(Header) == 27 * 4);

struct VertexArray {
  std::uint32_t type, flags, format, size, offset;
};

struct IqmMesh {
  std::string name, material;
  std::uint32_t first_vertex, num_vertexes, first_triangle, num_triangles;
};

struct Pose {
  int parent;
  std::uint32_t mask;
  std::array<float, 10> offset, scale;
};

struct Anim {
  std::string name;
  std::uint32_t first_frame, num_frames;
  float framerate;
  std::uint32_t flags;
};

std::string str(std::uint64_t v) { return std::to_string(v); }

// A parsed, range-checked IQM file. Constructing it validates the header and every table's extent.
class IqmFile {
 public:
  explicit IqmFile(const fs::path& path) {
    auto r = read_file_bytes(path);
    if (!r) throw InputError(r.error().message);
    bytes_ = std::move(r.value());
    if (bytes_.size() < 16 || std::memcmp(bytes_.data(), kMagic, 16) != 0)
      throw InputError("not an IQM file (magic \"INTERQUAKEMODEL\" missing)");
    if (bytes_.size() < kHeaderSize) throw InputError("truncated IQM header");
    std::memcpy(&h_, bytes_.data() + 16, sizeof h_);
    if (std::endian::native != std::endian::little) throw InputError("IQM needs a little-endian host");
    if (h_.version != 2) throw InputError("IQM version " + str(h_.version) + " is unsupported (only version 2)");
    if (h_.filesize > bytes_.size())
      throw InputError("truncated: header says " + str(h_.filesize) + " bytes, file has " + str(bytes_.size()));
    check_block("text", h_.ofs_text, h_.num_text, 1);
    check_block("meshes", h_.ofs_meshes, h_.num_meshes, 24);
    check_block("vertex arrays", h_.ofs_vertexarrays, h_.num_vertexarrays, 20);
    check_block("triangles", h_.ofs_triangles, h_.num_triangles, 12);
    check_block("joints", h_.ofs_joints, h_.num_joints, 48);
    check_block("poses", h_.ofs_poses, h_.num_poses, 88);
    check_block("anims", h_.ofs_anims, h_.num_anims, 20);
    check_block("frames", h_.ofs_frames, std::uint64_t(h_.num_frames) * h_.num_framechannels, 2);
    if (h_.num_text && bytes_[h_.ofs_text + h_.num_text - 1] != 0) throw InputError("IQM text block is not NUL-terminated");
  }

  const Header& header() const { return h_; }

  template <class T>
  T get(std::uint64_t ofs) const {
    if (ofs + sizeof(T) > h_.filesize) throw InputError("read past the end of the IQM data at byte " + str(ofs));
    T v;
    std::memcpy(&v, bytes_.data() + ofs, sizeof(T));
    return v;
  }
  float get_float(std::uint64_t ofs, const std::string& what) const {
    const float f = get<float>(ofs);
    if (!std::isfinite(f)) throw InputError("non-finite (NaN or Inf) value in " + what);
    return f;
  }

  std::string text(std::uint32_t ofs, const std::string& what) const {
    if (ofs >= h_.num_text) throw InputError(what + " name offset " + str(ofs) + " is outside the text block");
    const char* s = reinterpret_cast<const char*>(bytes_.data() + h_.ofs_text + ofs);
    return std::string(s);  // NUL-terminated: the block's last byte was checked to be 0
  }

  // Bytes of one component of a vertex array, or 0 for an unknown format.
  static std::uint64_t format_size(std::uint32_t f) {
    switch (f) {
      case IQM_BYTE: case IQM_UBYTE: return 1;
      case IQM_SHORT: case IQM_USHORT: case IQM_HALF: return 2;
      case IQM_INT: case IQM_UINT: case IQM_FLOAT: return 4;
      case IQM_DOUBLE: return 8;
      default: return 0;
    }
  }

  // Component c of vertex v as a double (integers raw, not normalized).
  double component(const VertexArray& va, std::uint64_t v, std::uint32_t c) const {
    const std::uint64_t ofs = va.offset + (v * va.size + c) * format_size(va.format);
    switch (va.format) {
      case IQM_BYTE: return get<std::int8_t>(ofs);
      case IQM_UBYTE: return get<std::uint8_t>(ofs);
      case IQM_SHORT: return get<std::int16_t>(ofs);
      case IQM_USHORT: return get<std::uint16_t>(ofs);
      case IQM_INT: return get<std::int32_t>(ofs);
      case IQM_UINT: return get<std::uint32_t>(ofs);
      case IQM_HALF: return half_to_double(get<std::uint16_t>(ofs));
      case IQM_FLOAT: return get<float>(ofs);
      case IQM_DOUBLE: return get<double>(ofs);
      default: break;
    }
    throw InputError("unknown vertex array format " + str(va.format));
  }

  // Largest magnitude of an integer format, so that colours map to [0,1].
  static double normalizer(std::uint32_t f) {
    switch (f) {
      case IQM_BYTE: return 127.0;
      case IQM_UBYTE: return 255.0;
      case IQM_SHORT: return 32767.0;
      case IQM_USHORT: return 65535.0;
      case IQM_INT: return 2147483647.0;
      case IQM_UINT: return 4294967295.0;
      default: return 1.0;
    }
  }

 private:
  void check_block(const char* what, std::uint64_t ofs, std::uint64_t count, std::uint64_t elem) const {
    if (count == 0) return;
    if (ofs < kHeaderSize || ofs > h_.filesize || count > (h_.filesize - ofs) / elem)
      throw InputError(std::string("IQM ") + what + " (" + str(count) + " at byte " + str(ofs) +
                       ") lie outside the " + str(h_.filesize) + "-byte file");
  }
  static double half_to_double(std::uint16_t h) {
    const int e = (h >> 10) & 0x1f, m = h & 0x3ff;
    const double sign = (h & 0x8000) ? -1.0 : 1.0;
    if (e == 0) return sign * std::ldexp(m, -24);
    if (e == 31) return m ? std::nan("") : sign * INFINITY;
    return sign * std::ldexp(m + 1024, e - 25);
  }

  std::vector<std::uint8_t> bytes_;
  Header h_{};
};

std::vector<VertexArray> vertex_arrays(const IqmFile& f) {
  const Header& h = f.header();
  std::vector<VertexArray> out;
  for (std::uint32_t i = 0; i < h.num_vertexarrays; ++i) {
    VertexArray va = f.get<VertexArray>(h.ofs_vertexarrays + 20ull * i);
    if (va.type > IQM_COLOR) continue;  // custom arrays: nothing of ours
    const std::uint64_t fs = IqmFile::format_size(va.format);
    if (fs == 0) throw InputError("vertex array " + str(i) + " has unknown format " + str(va.format));
    if (va.size == 0 || va.size > 16) throw InputError("vertex array " + str(i) + " has " + str(va.size) + " components");
    if (va.offset < kHeaderSize || va.offset + std::uint64_t(h.num_vertexes) * va.size * fs > h.filesize)
      throw InputError("vertex array " + str(i) + " lies outside the file");
    out.push_back(va);
  }
  return out;
}

std::vector<IqmMesh> meshes(const IqmFile& f) {
  const Header& h = f.header();
  std::vector<IqmMesh> out;
  for (std::uint32_t i = 0; i < h.num_meshes; ++i) {
    const std::uint64_t o = h.ofs_meshes + 24ull * i;
    IqmMesh m;
    m.name = f.text(f.get<std::uint32_t>(o), "mesh");
    m.material = f.text(f.get<std::uint32_t>(o + 4), "material");
    m.first_vertex = f.get<std::uint32_t>(o + 8);
    m.num_vertexes = f.get<std::uint32_t>(o + 12);
    m.first_triangle = f.get<std::uint32_t>(o + 16);
    m.num_triangles = f.get<std::uint32_t>(o + 20);
    if (std::uint64_t(m.first_vertex) + m.num_vertexes > h.num_vertexes ||
        std::uint64_t(m.first_triangle) + m.num_triangles > h.num_triangles)
      throw InputError("mesh '" + m.name + "' references vertices or triangles beyond the file's tables");
    out.push_back(std::move(m));
  }
  return out;
}

Skeleton joints(const IqmFile& f) {
  const Header& h = f.header();
  Skeleton s;
  for (std::uint32_t i = 0; i < h.num_joints; ++i) {
    const std::uint64_t o = h.ofs_joints + 48ull * i;
    Joint j;
    j.name = f.text(f.get<std::uint32_t>(o), "joint");
    j.parent = f.get<std::int32_t>(o + 4);
    if (j.parent < -1 || j.parent >= static_cast<int>(i))
      throw InputError("joint '" + j.name + "' has parent " + std::to_string(j.parent) + " (must precede it)");
    const std::string what = "joint '" + j.name + "'";
    float v[10];
    for (int k = 0; k < 10; ++k) v[k] = f.get_float(o + 8 + 4 * k, what);
    j.rest.t = Eigen::Vector3d(v[0], v[1], v[2]);
    Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);  // file order x y z w
    if (q.norm() < 1e-8) throw InputError(what + " has a zero rotation quaternion");
    j.rest.r = q.normalized();
    j.rest.s = Eigen::Vector3d(v[7], v[8], v[9]);
    if ((j.rest.s.array() <= 0).any()) throw InputError(what + " has a non-positive scale");
    s.joints.push_back(std::move(j));
  }
  return s;
}

std::vector<Pose> poses(const IqmFile& f) {
  const Header& h = f.header();
  std::vector<Pose> out;
  std::uint64_t channels = 0;
  for (std::uint32_t i = 0; i < h.num_poses; ++i) {
    const std::uint64_t o = h.ofs_poses + 88ull * i;
    Pose p;
    p.parent = f.get<std::int32_t>(o);
    p.mask = f.get<std::uint32_t>(o + 4);
    const std::string what = "pose " + str(i);
    for (int k = 0; k < 10; ++k) p.offset[k] = f.get_float(o + 8 + 4 * k, what);
    for (int k = 0; k < 10; ++k) p.scale[k] = f.get_float(o + 48 + 4 * k, what);
    channels += std::popcount(p.mask & 0x3ffu);
    out.push_back(p);
  }
  if (h.num_frames && channels != h.num_framechannels)
    throw InputError("poses animate " + str(channels) + " channels but frames hold " + str(h.num_framechannels));
  return out;
}

std::vector<Anim> anims(const IqmFile& f) {
  const Header& h = f.header();
  std::vector<Anim> out;
  for (std::uint32_t i = 0; i < h.num_anims; ++i) {
    const std::uint64_t o = h.ofs_anims + 20ull * i;
    Anim a;
    a.name = f.text(f.get<std::uint32_t>(o), "anim");
    a.first_frame = f.get<std::uint32_t>(o + 4);
    a.num_frames = f.get<std::uint32_t>(o + 8);
    a.framerate = f.get_float(o + 12, "anim '" + a.name + "'");
    a.flags = f.get<std::uint32_t>(o + 16);
    if (std::uint64_t(a.first_frame) + a.num_frames > h.num_frames)
      throw InputError("anim '" + a.name + "' uses frames beyond the file's " + str(h.num_frames));
    if (a.framerate < 0) throw InputError("anim '" + a.name + "' has a negative frame rate");
    // Frames without channels take no bytes, so only this bounds what a lying header can ask for.
    if (std::uint64_t(a.num_frames) * std::max<std::uint32_t>(h.num_poses, 1) > kMaxKeys)
      throw InputError("anim '" + a.name + "' claims an implausible " + str(a.num_frames) + " frames");
    out.push_back(std::move(a));
  }
  return out;
}

// Clips in the file's own (Z-up) frame. pose_to_joint maps every pose to a joint of the target
// skeleton (-1: dropped).
std::vector<Clip> read_clips(const IqmFile& f, const std::vector<int>& pose_to_joint, const Skeleton& target) {
  const Header& h = f.header();
  const auto ps = poses(f);
  std::vector<Clip> clips;
  for (const Anim& a : anims(f)) {
    Clip clip;
    clip.name = a.name;
    const double fps = a.framerate > 0 ? a.framerate : kDefaultFps;
    std::vector<double> times(a.num_frames);
    for (std::uint32_t k = 0; k < a.num_frames; ++k) times[k] = k / fps;
    std::uint32_t channel = 0;  // first frame channel of the current pose
    for (std::size_t p = 0; p < ps.size(); ++p) {
      const Pose& pose = ps[p];
      const std::uint32_t first_channel = channel;
      channel += std::popcount(pose.mask & 0x3ffu);
      const int j = pose_to_joint[p];
      if (j < 0) continue;
      JointAnimation ch;
      ch.joint = j;
      for (auto* tr : {&ch.translation.times, &ch.rotation.times, &ch.scale.times}) *tr = times;
      bool unit_scale = target.joints[j].rest.s.isOnes(1e-9);
      for (std::uint32_t k = 0; k < a.num_frames; ++k) {
        const std::uint64_t row = h.ofs_frames + 2ull * (std::uint64_t(a.first_frame + k) * h.num_framechannels);
        double v[10];
        std::uint32_t c = first_channel;
        for (int i = 0; i < 10; ++i) {
          v[i] = pose.offset[i];
          if (pose.mask & (1u << i)) v[i] += f.get<std::uint16_t>(row + 2ull * c++) * double(pose.scale[i]);
        }
        Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
        if (!(q.norm() > 1e-8)) throw InputError("anim '" + a.name + "' has a zero rotation in frame " + str(k));
        q.normalize();
        // Neighbouring keys on the same hemisphere, so linear interpolation takes the short way.
        if (k && q.dot(ch.rotation.values.back()) < 0) q.coeffs() *= -1;
        ch.translation.values.emplace_back(v[0], v[1], v[2]);
        ch.rotation.values.push_back(q);
        ch.scale.values.emplace_back(v[7], v[8], v[9]);
        if (!ch.scale.values.back().isOnes(1e-6)) unit_scale = false;
        if ((ch.scale.values.back().array() <= 0).any())
          throw InputError("anim '" + a.name + "' has a non-positive scale in frame " + str(k));
      }
      // A scale track of ones over a unit rest scale samples exactly like no track: skip it.
      if (unit_scale) ch.scale = {};
      if (a.num_frames) clip.channels.push_back(std::move(ch));
    }
    clips.push_back(std::move(clip));
  }
  return clips;
}

// Maps the poses of an animation file onto `skeleton`: by joint name when the file has joints,
// else by index.
std::vector<int> map_poses(const IqmFile& f, const Skeleton& skeleton) {
  const Header& h = f.header();
  std::vector<int> map(h.num_poses, -1);
  if (h.num_joints) {
    if (h.num_poses != h.num_joints)
      throw InputError("file has " + str(h.num_joints) + " joints but " + str(h.num_poses) + " poses");
    const Skeleton own = joints(f);
    for (int p = 0; p < own.size(); ++p) map[p] = skeleton.find(own.joints[p].name);
    if (std::all_of(map.begin(), map.end(), [](int j) { return j < 0; }))
      throw InputError("no joint of this file is in the model's skeleton");
    return map;
  }
  if (static_cast<int>(h.num_poses) != skeleton.size())
    throw InputError("animation has " + str(h.num_poses) + " poses for a skeleton of " +
                     std::to_string(skeleton.size()) + " joints");
  const auto ps = poses(f);
  for (int p = 0; p < skeleton.size(); ++p) {
    if (ps[p].parent != skeleton.joints[p].parent)
      throw InputError("pose " + std::to_string(p) + " has parent " + std::to_string(ps[p].parent) + " but joint '" +
                       skeleton.joints[p].name + "' has parent " + std::to_string(skeleton.joints[p].parent));
    map[p] = p;
  }
  return map;
}

// IQM and Cube 2 are Z-up; we are +Y up, right-handed (like glTF): (x, y, z) -> (x, z, -y).
Eigen::Matrix3d z_up_to_y_up() {
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  return R;
}

// ---------------------------------------------------------------------------------------------
// ---------------------------------------------------------------------------------------------

// Reverses every triangle when the winding disagrees with the file's vertex normals, so that
// faces are counter-clockwise seen from outside (Mesh::F's convention).
void orient_by_normals(Mesh& m) {
  if (!m.has_normals()) return;
  double agree = 0;
  for (int f = 0; f < m.num_faces(); ++f) {
    const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a);
    const Eigen::Vector3d vn = m.N.row(m.FN(f, 0)) + m.N.row(m.FN(f, 1)) + m.N.row(m.FN(f, 2));
    const double d = n.dot(vn);
    agree += d > 0 ? 1 : d < 0 ? -1 : 0;
  }
  if (agree >= 0) return;
  for (auto* t : {&m.F, &m.FTC, &m.FN})
    if (t->rows()) t->col(1).swap(t->col(2));
}

// Mesh, skeleton, weights and materials of a base model, in the file's frame.
void read_geometry(const IqmFile& f, const fs::path& path, RiggedModel& m) {
  const Header& h = f.header();
  const auto arrays = vertex_arrays(f);
  const VertexArray* pos = nullptr;
  const VertexArray *uv = nullptr, *nrm = nullptr, *bidx = nullptr, *bwgt = nullptr, *col = nullptr;
  for (const auto& va : arrays) {
    const VertexArray** slot = va.type == IQM_POSITION ? &pos : va.type == IQM_TEXCOORD ? &uv
                             : va.type == IQM_NORMAL ? &nrm : va.type == IQM_BLENDINDEXES ? &bidx
                             : va.type == IQM_BLENDWEIGHTS ? &bwgt : va.type == IQM_COLOR ? &col : nullptr;
    if (slot && !*slot) *slot = &va;
  }
  const std::uint32_t nv = h.num_vertexes;
  if (nv && !pos) throw InputError("IQM file has vertices but no position array");
  if (pos && pos->size < 3) throw InputError("IQM positions have " + str(pos->size) + " components, need 3");
  if (uv && uv->size < 2) throw InputError("IQM texture coordinates have " + str(uv->size) + " components, need 2");
  if (nrm && nrm->size < 3) throw InputError("IQM normals have " + str(nrm->size) + " components, need 3");
  if (col && col->size < 3) throw InputError("IQM colours have " + str(col->size) + " components, need 3 or 4");

  Mesh& mesh = m.mesh;
  mesh.V.resize(nv, 3);
  for (std::uint32_t v = 0; v < nv; ++v)
    for (int c = 0; c < 3; ++c) mesh.V(v, c) = f.component(*pos, v, c);
  if (!mesh.V.allFinite()) throw InputError("non-finite (NaN or Inf) vertex position");

  mesh.F.resize(h.num_triangles, 3);
  for (std::uint32_t t = 0; t < h.num_triangles; ++t)
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t i = f.get<std::uint32_t>(h.ofs_triangles + 12ull * t + 4 * c);
      if (i >= nv) throw InputError("triangle " + str(t) + " uses vertex " + str(i) + " of " + str(nv));
      mesh.F(t, c) = static_cast<int>(i);
    }
  if (uv) {
    mesh.TC.resize(nv, 2);
    for (std::uint32_t v = 0; v < nv; ++v)
      for (int c = 0; c < 2; ++c) mesh.TC(v, c) = f.component(*uv, v, c);
    if (!mesh.TC.allFinite()) throw InputError("non-finite (NaN or Inf) texture coordinate");
    mesh.FTC = mesh.F;  // IQM stores v downwards, as glTF does
  }
  if (nrm) {
    mesh.N.resize(nv, 3);
    for (std::uint32_t v = 0; v < nv; ++v) {
      Eigen::Vector3d n(f.component(*nrm, v, 0), f.component(*nrm, v, 1), f.component(*nrm, v, 2));
      if (!n.allFinite()) throw InputError("non-finite (NaN or Inf) vertex normal");
      mesh.N.row(v) = n.norm() > 0 ? n.normalized() : Eigen::Vector3d::UnitZ();
    }
    mesh.FN = mesh.F;
  }
  if (col) {
    mesh.C.setOnes(nv, 4);
    const double scale = IqmFile::normalizer(col->format);
    for (std::uint32_t v = 0; v < nv; ++v)
      for (std::uint32_t c = 0; c < std::min<std::uint32_t>(col->size, 4); ++c)
        mesh.C(v, c) = std::clamp(f.component(*col, v, c) / scale, 0.0, 1.0);
    if (!mesh.C.allFinite()) throw InputError("non-finite (NaN or Inf) vertex colour");
  }
  orient_by_normals(mesh);

  m.skeleton = joints(f);
  const int nj = m.skeleton.size();
  if (nj) {
    std::vector<std::vector<Influence>> infl(nv);
    if (bidx && bwgt) {
      const std::uint32_t k = std::min(bidx->size, bwgt->size);
      for (std::uint32_t v = 0; v < nv; ++v)
        for (std::uint32_t c = 0; c < k; ++c) {
          const double w = f.component(*bwgt, v, c);
          if (!std::isfinite(w) || w < 0) throw InputError("vertex " + str(v) + " has an invalid blend weight");
          if (w == 0) continue;  // an unused slot may hold any index
          const double j = f.component(*bidx, v, c);
          if (!(j >= 0 && j < nj) || j != std::floor(j))
          {
            std::ostringstream msg;
            msg << "vertex " << v << " is weighted to joint " << j << " of " << nj;
            throw InputError(msg.str());
          }
          infl[v].push_back({static_cast<int>(j), w});
        }
    }
    m.weights = make_weights(nv, nj, infl);
    // Vertices without weights would collapse to the origin when posed; tie them to the first root.
    const auto unweighted = normalize_weights(m.weights);
    if (!unweighted.empty()) {
      for (int v : unweighted) infl[v] = {{m.skeleton.roots().front(), 1.0}};
      m.weights = make_weights(nv, nj, infl);
      normalize_weights(m.weights);
    }
    rebind_to_rest(m.skeleton);
  }

  // One material per IQM mesh; its texture from the .cfg's iqmskin line, else from the IQM material
  // string when that names an image beside the model. Missing textures are skipped.
  const auto ms = meshes(f);
  if (!ms.empty()) {
    const fs::path folder = path.parent_path().empty() ? fs::path(".") : path.parent_path();
    const CubeConfig cfg = read_cube_configs(folder);
    std::map<fs::path, int> image_of_file;
    mesh.FM = Eigen::VectorXi::Constant(mesh.num_faces(), static_cast<int>(ms.size()));
    bool uncovered = false;
    for (std::size_t i = 0; i < ms.size(); ++i) {
      Material mat;
      mat.name = ms[i].name.empty() ? "material" + std::to_string(i) : ms[i].name;
      fs::path tex;
      if (auto it = cfg.skins.find(ms[i].name); it != cfg.skins.end()) tex = resolve_beside(folder, it->second);
      if (tex.empty()) tex = resolve_beside(folder, strip_texture_flags(ms[i].material));
      if (!tex.empty()) {
        auto found = image_of_file.find(tex);
        if (found != image_of_file.end()) {
          mat.base_color_image = found->second;
        } else if (auto img = read_image(tex)) {
          mat.base_color_image = static_cast<int>(m.images.size());
          image_of_file[tex] = mat.base_color_image;
          m.images.push_back(std::move(*img));
        }
      }
      m.materials.push_back(std::move(mat));
      for (std::uint32_t t = 0; t < ms[i].num_triangles; ++t) mesh.FM[ms[i].first_triangle + t] = static_cast<int>(i);
    }
    for (int t = 0; t < mesh.FM.size(); ++t) uncovered |= mesh.FM[t] == static_cast<int>(ms.size());
    if (uncovered) m.materials.push_back(Material{"default"});
  }
}

// Clips of an animation file in the IQM frame, mapped onto `skeleton`.
std::vector<Clip> read_raw_clips(const fs::path& path, const Skeleton& skeleton) {
  const IqmFile f(path);
  if (f.header().num_anims == 0) throw InputError("IQM file has no animations");
  if (skeleton.empty()) throw InputError("cannot map IQM animations onto a model without joints");
  auto clips = read_clips(f, map_poses(f, skeleton), skeleton);
  for (auto& c : clips)
    if (c.name.empty()) c.name = path.stem().string();
  return clips;
}

void make_clip_names_unique(std::vector<Clip>& clips) {
  std::set<std::string> used;
  for (auto& c : clips) {
    const std::string base = c.name;
    for (int k = 2; !used.insert(c.name).second; ++k) c.name = base + "." + std::to_string(k);
  }
}

}  // namespace

Result<RiggedModel> read_iqm(const fs::path& path, bool sibling_animations) {
  auto base = guard(path.string(), [&]() -> RiggedModel {
    const IqmFile f(path);
    RiggedModel m;
    if (f.header().num_triangles == 0 && f.header().num_joints == 0)
      throw InputError(f.header().num_anims ? "animation-only IQM file (no mesh, no joints): attach it to its model as clips"
                                            : "IQM file has no triangles");
    read_geometry(f, path, m);
    if (f.header().num_anims && f.header().num_joints) {
      std::vector<int> identity(f.header().num_poses, -1);
      if (f.header().num_poses != f.header().num_joints)
        throw InputError("file has " + str(f.header().num_joints) + " joints but " + str(f.header().num_poses) + " poses");
      for (std::size_t p = 0; p < identity.size(); ++p) identity[p] = static_cast<int>(p);
      m.clips = read_clips(f, identity, m.skeleton);
      for (auto& c : m.clips)
        if (c.name.empty()) c.name = path.stem().string();
    }
    m.meta.source_file = path.string();
    m.meta.name = path.stem().string();
    return m;
  });
  if (!base) return base;
  RiggedModel& m = base.value();

  if (sibling_animations && m.rigged()) {
    const fs::path folder = path.parent_path().empty() ? fs::path(".") : path.parent_path();
    std::error_code ec;
    std::set<fs::path> attached{fs::weakly_canonical(path, ec)};
    for (const auto& name : read_cube_configs(folder).anim_files) {
      const fs::path file = resolve_beside(folder, name);
      if (file.empty()) continue;  // Cube 2 configs list animations its packages may not ship
      if (!attached.insert(fs::weakly_canonical(file, ec)).second) continue;
      auto clips = guard(file.string(), [&] { return read_raw_clips(file, m.skeleton); });
      if (!clips) return clips.error();
      for (auto& c : clips.value()) m.clips.push_back(std::move(c));
    }
  }
  return guard(path.string(), [&]() -> RiggedModel {
    make_clip_names_unique(m.clips);
    transform_model(m, 1.0, z_up_to_y_up(), Eigen::Vector3d::Zero());
    return std::move(m);
  });
}

std::vector<fs::path> iqm_attached_files(const fs::path& path) {
  const fs::path folder = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  std::set<fs::path> files;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(folder, ec))
    if (e.is_regular_file(ec) && lower_extension(e.path()) == "cfg") files.insert(e.path());
  for (const auto& name : read_cube_configs(folder).anim_files)
    if (fs::path f = resolve_beside(folder, name); !f.empty()) files.insert(f);
  files.erase(path);
  return {files.begin(), files.end()};
}

Result<std::vector<Clip>> read_iqm_clips(const fs::path& path, const Skeleton& skeleton) {
  return guard(path.string(), [&] {
    // Convert with the same code as read_iqm's models: a model holding just the skeleton and clips.
    RiggedModel tmp;
    tmp.skeleton = skeleton;
    tmp.clips = read_raw_clips(path, skeleton);
    transform_model(tmp, 1.0, z_up_to_y_up(), Eigen::Vector3d::Zero());
    return std::move(tmp.clips);
  });
}

}  // namespace chimera::io
