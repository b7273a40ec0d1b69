// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/io/gltf_primitive.hpp"

#include <Eigen/LU>
#include <cmath>

#include "chimera/core/status.hpp"
#include "chimera/io/gltf_errors.hpp"
#include "chimera/io/gltf_accessor.hpp"

namespace chimera::io {

using namespace gltf_detail;

namespace tg = tinygltf;

namespace {


constexpr double kWeightSumTolerance = 1e-2;

template <class M>
M to_matrix(const Decoded& d, int cols) {
  M m(d.count, cols);
  for (int i = 0; i < d.count; ++i)
    for (int c = 0; c < cols; ++c) m(i, c) = d(i, c);
  return m;
}

}  // namespace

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

}  // namespace chimera::io
