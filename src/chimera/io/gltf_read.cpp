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

#include "chimera/io/gltf_errors.hpp"
#include "chimera/core/file.hpp"
#include "chimera/core/geometry.hpp"
#include "chimera/io/formats.hpp"
#include "chimera/io/gltf_accessor.hpp"
#include "chimera/io/gltf_container.hpp"
#include "chimera/io/gltf_material.hpp"
#include "chimera/io/gltf_primitive.hpp"
#include "chimera/io/gltf_extras.hpp"

namespace chimera::io {

using namespace gltf_detail;

namespace fs = std::filesystem;

namespace {

namespace tg = tinygltf;
using nlohmann::json;

static_assert(std::endian::native == std::endian::little, "the glTF reader assumes a little-endian host");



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

std::string unique_name(std::string name, std::set<std::string>& used) {
  std::string u = name;
  for (int k = 2; !used.insert(u).second; ++k) u = name + "." + std::to_string(k);
  return u;
}

// The scene whose nodes are imported: the default one, else the first; -1 when there is none.
int imported_scene(const tg::Model& g) {
  int scene = g.defaultScene >= 0 ? g.defaultScene : (g.scenes.empty() ? -1 : 0);
  if (scene >= static_cast<int>(g.scenes.size())) fail("default scene " + std::to_string(scene) + " does not exist");
  return scene;
}

// The nodes of that scene (or, without one, of every root node), depth first.
std::vector<int> scene_nodes(const tg::Model& g, const Hierarchy& h, int scene) {
  const int num_nodes = static_cast<int>(g.nodes.size());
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
  return order;
}

// The skins whose joints are all joints of the skeleton (node_joint: node -> joint), each
// mapped skin.joints index -> joint; the others' meshes are dropped.
std::map<int, std::vector<int>> skins_joining(const tg::Model& g, const std::map<int, long long>& skin_vertices,
                                              const std::map<int, int>& node_joint) {
  std::map<int, std::vector<int>> skin_map;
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
  return skin_map;
}

// A node that instances a mesh, with its skin (-1: rigid).
struct MeshInstance {
  int node, mesh, skin;
};

// The primitives of the mesh instances (a skinned one only when its skin joins the skeleton:
// skin_map). Primitives that share their attribute accessors (as this project's writer emits one
// per material) share one vertex block, so vertex order survives a round trip.
void decode_primitives(const tg::Model& g, const std::vector<MeshInstance>& instances,
                       const std::map<int, std::vector<int>>& skin_map, std::vector<Block>& blocks,
                       std::vector<Piece>& pieces) {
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
}

// Bind space -> rest space per skin (see the top of this file): M = G_k IB_k of the joint k
// carrying the most weight in that skin's blocks, snapped when axis aligned; an error when it is
// singular. The chosen skin's inverse bind matrices (chosen_ib, per joint) become IB_j M^-1.
std::map<int, Eigen::Matrix4d> bind_to_rest_transforms(const tg::Model& g, const std::vector<Block>& blocks,
                                                       const std::map<int, std::vector<int>>& skin_map, int chosen,
                                                       const std::vector<Eigen::Matrix4d>& chosen_ib, RiggedModel& m) {
  const int J = m.skeleton.size();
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
  return bind_to_rest;
}

// One mesh from the decoded blocks and pieces (corner tables index the per-vertex tables until
// welding), the materials (a default one for pieces without), normals for blocks without, and,
// with J joints, the weights with each block's skin joints mapped by skin_map to the skeleton's.
void assemble_mesh(const tg::Model& g, const std::vector<Block>& blocks, const std::vector<Piece>& pieces,
                   const std::map<int, std::vector<int>>& skin_map, int J, RiggedModel& m) {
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
      const std::vector<int>* map = b.skin >= 0 ? &skin_map.at(b.skin) : nullptr;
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
}

// The animations: channels on joints (node_joint: node -> joint, folds per joint) become tracks;
// morph weights and other nodes are not ours. A chimera source clip goes to m.source_clips by its
// extras, the others to m.clips under unique names (three.js names unnamed clips the same way).
void read_animations(const tg::Model& g, const std::map<int, int>& node_joint, const std::vector<Fold>& folds,
                     RiggedModel& m) {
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
}

// The metadata's part lists index the welded mesh and the skeleton: every face, joint and loop
// vertex must exist.
void check_part_indices(const RiggedModel& m) {
  const int J = m.skeleton.size();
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
}

RiggedModel convert(const tg::Model& g) {
  RiggedModel m;
  const Hierarchy h = build_hierarchy(g);
  const int num_nodes = static_cast<int>(g.nodes.size());

  // The scene whose nodes are imported, depth first.
  const int scene = imported_scene(g);
  const std::vector<int> order = scene_nodes(g, h, scene);

  // Mesh instances, and the vertices each skin carries.
  std::vector<MeshInstance> instances;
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
  const std::map<int, std::vector<int>> skin_map =
      chosen >= 0 ? skins_joining(g, skin_vertices, node_joint) : std::map<int, std::vector<int>>{};

  std::vector<Block> blocks;
  std::vector<Piece> pieces;
  decode_primitives(g, instances, skin_map, blocks, pieces);
  if (pieces.empty()) fail("empty mesh: no triangles in the scene");

  // Bind space -> rest space per skin (see the top of this file).
  std::map<int, Eigen::Matrix4d> bind_to_rest = bind_to_rest_transforms(g, blocks, skin_map, chosen, chosen_ib, m);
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

  assemble_mesh(g, blocks, pieces, skin_map, J, m);

  for (size_t i = 0; i < g.images.size(); ++i) m.images.push_back(convert_image(g, g.images[i], static_cast<int>(i)));

  read_animations(g, node_joint, folds, m);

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
  check_part_indices(m);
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
