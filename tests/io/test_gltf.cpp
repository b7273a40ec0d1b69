// SPDX-License-Identifier: GPL-3.0-or-later
// glTF import and export: round trips of the bundled characters, merging, bind/rest handling,
// metadata in extras, and one clear error per kind of malformed file.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "../shared/file_bytes.hpp"
#include "../shared/data_path.hpp"
#include "chimera/core/geometry.hpp"
#include "chimera/core/skinning.hpp"
#include "chimera/core/topology.hpp"
#include "chimera/io/formats.hpp"
#include "chimera/io/load.hpp"

using namespace chimera;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using chimera_test::data;

// A fresh directory per test, removed afterwards.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string(info->test_suite_name()) + "_" + info->name();
    for (char& c : name)
      if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    path_ = fs::temp_directory_path() / ("chimera_gltf_" + std::to_string(::getpid()) + "_" + name);
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  fs::path operator/(const std::string& f) const { return path_ / f; }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

using chimera_test::read_bytes;
using chimera_test::write_bytes;

RiggedModel load_ok(const fs::path& p) {
  auto r = io::load_model(p);
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().what());
  if (!r.ok()) return {};
  return std::move(r.value());
}

Eigen::MatrixXd dense(const SkinWeights& w) { return Eigen::MatrixXd(w); }

// ----------------------------------------------------------------------------------------------
// A small glTF document builder for synthetic and corrupted files.

struct Doc {
  json j;
  std::string bin;

  Doc() {
    j["asset"] = {{"version", "2.0"}};
    j["bufferViews"] = json::array();
    j["accessors"] = json::array();
  }
  template <class T>
  int accessor(const std::vector<T>& v, int ctype, const char* type, int comps, json extra = json::object()) {
    while (bin.size() % 4) bin.push_back('\0');
    j["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", v.size() * sizeof(T)}});
    bin.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
    json a = {{"bufferView", j["bufferViews"].size() - 1},
              {"componentType", ctype},
              {"count", v.size() / comps},
              {"type", type}};
    a.update(extra);
    j["accessors"].push_back(a);
    return static_cast<int>(j["accessors"].size()) - 1;
  }
  void finish_buffer() {
    while (bin.size() % 4) bin.push_back('\0');
    j["buffers"] = json::array({{{"byteLength", bin.size()}}});
  }
  std::string glb() {
    finish_buffer();
    std::string js = j.dump();
    while (js.size() % 4) js.push_back(' ');
    std::string out = "glTF";
    auto u32 = [&](std::uint32_t x) { out.append(reinterpret_cast<const char*>(&x), 4); };
    u32(2);
    u32(static_cast<std::uint32_t>(12 + 8 + js.size() + 8 + bin.size()));
    u32(static_cast<std::uint32_t>(js.size()));
    out += "JSON";
    out += js;
    u32(static_cast<std::uint32_t>(bin.size()));
    out.append("BIN\0", 4);
    out += bin;
    return out;
  }
  // A .gltf whose buffer is the external file `uri` (written separately by the caller).
  std::string gltf(const std::string& uri) {
    finish_buffer();
    j["buffers"][0]["uri"] = uri;
    return j.dump(1);
  }
};

constexpr int kFloat = 5126, kUByte = 5121, kUShort = 5123;

struct TetOptions {
  std::vector<float> positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  std::vector<std::uint16_t> indices = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
  std::vector<std::uint8_t> joints = {0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
  std::vector<float> weights = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
  bool two_primitives = false;  // split the faces over two primitives with their own vertices
  bool armature_parent = false;  // a rotated, translated non-joint node above the root joint
};

// A tetrahedron skinned to a two-joint chain with a one-second clip bending the child.
Doc skinned_tetrahedron(const TetOptions& o = {}) {
  Doc d;
  auto bounds = [](const std::vector<float>& p) {
    json mn = {1e30, 1e30, 1e30}, mx = {-1e30, -1e30, -1e30};
    for (size_t i = 0; i < p.size(); ++i)
      if (std::isfinite(p[i])) {
        mn[i % 3] = std::min(mn[i % 3].get<double>(), double(p[i]));
        mx[i % 3] = std::max(mx[i % 3].get<double>(), double(p[i]));
      }
    return json{{"min", mn}, {"max", mx}};
  };
  json prims = json::array();
  if (!o.two_primitives) {
    const int pos = d.accessor(o.positions, kFloat, "VEC3", 3, bounds(o.positions));
    const int idx = d.accessor(o.indices, kUShort, "SCALAR", 1);
    const int jnt = d.accessor(o.joints, kUByte, "VEC4", 4);
    const int wgt = d.accessor(o.weights, kFloat, "VEC4", 4);
    prims.push_back({{"attributes", {{"POSITION", pos}, {"JOINTS_0", jnt}, {"WEIGHTS_0", wgt}}}, {"indices", idx}});
  } else {
    // Faces 0-1 and faces 2-3 each get their own copy of the vertices.
    for (int half = 0; half < 2; ++half) {
      std::vector<std::uint16_t> idx(o.indices.begin() + 6 * half, o.indices.begin() + 6 * half + 6);
      const int pos = d.accessor(o.positions, kFloat, "VEC3", 3, bounds(o.positions));
      const int ia = d.accessor(idx, kUShort, "SCALAR", 1);
      const int jnt = d.accessor(o.joints, kUByte, "VEC4", 4);
      const int wgt = d.accessor(o.weights, kFloat, "VEC4", 4);
      prims.push_back({{"attributes", {{"POSITION", pos}, {"JOINTS_0", jnt}, {"WEIGHTS_0", wgt}}}, {"indices", ia}});
    }
  }
  // Inverse bind matrices (column-major): the root at the origin, the child at (0, 0.5, 0).
  std::vector<float> ibm = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -0.5f, 0, 1};
  const float s = std::sqrt(0.5f);
  const int times = d.accessor(std::vector<float>{0, 1}, kFloat, "SCALAR", 1, {{"min", {0}}, {"max", {1}}});
  const int rots = d.accessor(std::vector<float>{0, 0, 0, 1, 0, 0, s, s}, kFloat, "VEC4", 4);
  const int moves = d.accessor(std::vector<float>{0, 0, 0, 0, 0, 2}, kFloat, "VEC3", 3);
  json nodes = json::array({{{"name", "tetrahedron"}, {"mesh", 0}, {"skin", 0}},
                            {{"name", "root"}, {"children", {2}}},
                            {{"name", "child"}, {"translation", {0.0, 0.5, 0.0}}}});
  json scene_nodes = {0, 1};
  if (o.armature_parent) {
    // Rotate 90 degrees about X and lift by 3; the bind matrices then include it too.
    nodes.push_back({{"name", "armature"}, {"children", {1}}, {"rotation", {std::sqrt(0.5), 0, 0, std::sqrt(0.5)}},
                     {"translation", {0, 3, 0}}});
    scene_nodes = {0, 3};
    // IB = (A * L)^-1 with A = armature: x -> R x + (0,3,0), R: y -> z, z -> -y.
    ibm = {1, 0, 0, 0, 0, 0, -1, 0, 0, 1, 0, 0, 0, 0, 3, 1, 1, 0, 0, 0, 0, 0, -1, 0, 0, 1, 0, 0, 0, -0.5f, 3, 1};
  }
  const int ib = d.accessor(ibm, kFloat, "MAT4", 16);
  d.j["scene"] = 0;
  d.j["scenes"] = json::array({{{"nodes", scene_nodes}}});
  d.j["nodes"] = nodes;
  d.j["meshes"] = json::array({{{"primitives", prims}}});
  d.j["skins"] = json::array({{{"joints", {1, 2}}, {"inverseBindMatrices", ib}}});
  d.j["animations"] = json::array(
      {{{"name", "Bend"},
        {"samplers", {{{"input", times}, {"output", rots}, {"interpolation", "LINEAR"}},
                      {{"input", times}, {"output", moves}, {"interpolation", "STEP"}}}},
        {"channels", {{{"sampler", 0}, {"target", {{"node", 2}, {"path", "rotation"}}}},
                      {{"sampler", 1}, {"target", {{"node", 1}, {"path", "translation"}}}}}}}});
  return d;
}

// The error for a file, checking that it is a one-line BadInput one.
std::string load_error(const fs::path& p) {
  auto r = io::read_gltf(p);
  EXPECT_FALSE(r.ok()) << p;
  if (r.ok()) return "";
  EXPECT_EQ(r.error().kind, ErrorKind::BadInput) << r.error().what();
  EXPECT_EQ(r.error().what().find('\n'), std::string::npos) << r.error().what();
  auto l = io::load_model(p);
  EXPECT_FALSE(l.ok());
  return r.error().message;
}

// ----------------------------------------------------------------------------------------------

void expect_same_model(const RiggedModel& a, const RiggedModel& b) {
  ASSERT_EQ(a.mesh.num_vertices(), b.mesh.num_vertices());
  ASSERT_EQ(a.mesh.num_faces(), b.mesh.num_faces());
  EXPECT_LE((a.mesh.V - b.mesh.V).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_EQ(a.mesh.F, b.mesh.F);
  EXPECT_EQ(a.mesh.has_uv(), b.mesh.has_uv());
  ASSERT_EQ(a.skeleton.size(), b.skeleton.size());
  for (int j = 0; j < a.skeleton.size(); ++j) {
    EXPECT_EQ(a.skeleton.joints[j].name, b.skeleton.joints[j].name);
    EXPECT_EQ(a.skeleton.joints[j].parent, b.skeleton.joints[j].parent);
    EXPECT_EQ(a.skeleton.joints[j].label, b.skeleton.joints[j].label);
  }
  if (a.rigged()) {
    ASSERT_EQ(a.weights.rows(), b.weights.rows());
    ASSERT_EQ(a.weights.cols(), b.weights.cols());
    EXPECT_LE((dense(a.weights) - dense(b.weights)).cwiseAbs().maxCoeff(), 1e-6);
  }
  ASSERT_EQ(a.clips.size(), b.clips.size());
  const double diag = bounding_box(a.mesh.V).diagonal();
  for (size_t c = 0; c < a.clips.size(); ++c) {
    const Clip& ca = a.clips[c];
    const Clip& cb = b.clips[c];
    EXPECT_EQ(ca.name, cb.name);
    EXPECT_NEAR(ca.duration(), cb.duration(), 1e-6);
    for (double f : {0.0, 0.13, 0.5, 0.77, 1.0}) {
      const double t = f * ca.duration();
      const auto pa = sample_clip(a.skeleton, ca, t), pb = sample_clip(b.skeleton, cb, t);
      for (int j = 0; j < a.skeleton.size(); ++j) {
        EXPECT_LE((pa[j].t - pb[j].t).norm(), 1e-6 * std::max(1.0, pa[j].t.norm())) << ca.name << " t=" << t << " joint " << j;
        EXPECT_GE(std::abs(pa[j].r.normalized().dot(pb[j].r.normalized())), 1 - 1e-9) << ca.name << " t=" << t;
        EXPECT_LE((pa[j].s - pb[j].s).norm(), 1e-6) << ca.name << " t=" << t;
      }
      // The posed surfaces agree as well.
      EXPECT_LE((pose_vertices(a, pa) - pose_vertices(b, pb)).cwiseAbs().maxCoeff(), 1e-5 * diag);
    }
  }
  ASSERT_EQ(a.images.size(), b.images.size());
  for (size_t i = 0; i < a.images.size(); ++i) {
    EXPECT_EQ(a.images[i].bytes, b.images[i].bytes);
    EXPECT_EQ(a.images[i].mime_type, b.images[i].mime_type);
  }
  ASSERT_EQ(a.materials.size(), b.materials.size());
  for (size_t i = 0; i < a.materials.size(); ++i) {
    EXPECT_EQ(a.materials[i].base_color_image, b.materials[i].base_color_image);
    EXPECT_LE((a.materials[i].base_color - b.materials[i].base_color).norm(), 1e-6);
  }
}

class GltfRoundTrip : public ::testing::TestWithParam<const char*> {};

TEST_P(GltfRoundTrip, GlbKeepsGeometryWeightsClipsAndTextures) {
  TempDir tmp;
  const RiggedModel a = load_ok(data(GetParam()));
  ASSERT_TRUE(a.rigged());
  ASSERT_FALSE(a.clips.empty());
  const int k = std::clamp(max_influences(a.weights), 4, 8);
  const fs::path out = tmp / "out.glb";
  ASSERT_TRUE(io::write_glb(a, out, k, true).ok());
  const std::string bytes = read_bytes(out);
  ASSERT_GE(bytes.size(), 12u);
  EXPECT_EQ(bytes.substr(0, 4), "glTF");
  std::uint32_t length = 0;
  std::memcpy(&length, bytes.data() + 8, 4);
  EXPECT_EQ(length, bytes.size());
  const RiggedModel b = load_ok(out);
  expect_same_model(a, b);

  // A second trip changes nothing more.
  const fs::path out2 = tmp / "out2.glb";
  ASSERT_TRUE(io::write_glb(b, out2, k, true).ok());
  expect_same_model(b, load_ok(out2));
}

TEST_P(GltfRoundTrip, GltfWithEmbeddedBufferMatchesGlb) {
  TempDir tmp;
  const RiggedModel a = load_ok(data(GetParam()));
  const fs::path out = tmp / "out.gltf";
  ASSERT_TRUE(io::write_glb(a, out, 4, false).ok());
  const json doc = json::parse(read_bytes(out));
  ASSERT_EQ(doc["buffers"].size(), 1u);
  EXPECT_EQ(doc["buffers"][0]["uri"].get<std::string>().rfind("data:application/octet-stream;base64,", 0), 0u);
  EXPECT_EQ(doc["asset"]["generator"], "chimera");
  expect_same_model(a, load_ok(out));
}

INSTANTIATE_TEST_SUITE_P(Bundled, GltfRoundTrip,
                         ::testing::Values("fox/Fox.glb", "cesium_man/CesiumMan.glb", "rigged_figure/RiggedFigure.glb"),
                         [](const auto& info) { return fs::path(info.param).stem().string(); });

TEST(GltfRead, FoxIsClosedWithOneComponent) {
  const RiggedModel fox = load_ok(data("fox/Fox.glb"));
  const TopologyReport r = analyze_topology(fox.mesh.F, fox.mesh.num_vertices());
  EXPECT_TRUE(r.closed());
  EXPECT_EQ(r.components, 1);
  EXPECT_EQ(fox.skeleton.size(), 24);
  ASSERT_EQ(fox.clips.size(), 3u);
  EXPECT_EQ(fox.clips[0].name, "Survey");
  EXPECT_EQ(fox.clips[1].name, "Walk");
  EXPECT_EQ(fox.clips[2].name, "Run");
  ASSERT_EQ(fox.images.size(), 1u);
  EXPECT_EQ(fox.images[0].mime_type, "image/png");
  EXPECT_EQ(fox.materials.at(0).base_color_image, 0);
  EXPECT_TRUE(fox.mesh.has_uv());
}

TEST(GltfRead, CesiumManSkinnedAtRestReproducesVertices) {
  const RiggedModel m = load_ok(data("cesium_man/CesiumMan.glb"));
  ASSERT_TRUE(m.rigged());
  EXPECT_EQ(m.skeleton.size(), 19);
  const MatrixX3d posed =
      linear_blend_skinning(m.mesh.V, m.weights, skinning_matrices(m.skeleton, rest_pose(m.skeleton)));
  const double diag = bounding_box(m.mesh.V).diagonal();
  EXPECT_LE((posed - m.mesh.V).rowwise().norm().maxCoeff(), 1e-4 * diag);
  // The Z_UP and Armature nodes are folded into the root: the figure stands along +Y as shown.
  const Box box = bounding_box(m.mesh.V);
  EXPECT_GT(box.size().y(), box.size().x());
  EXPECT_GT(box.size().y(), box.size().z());
  EXPECT_NEAR(box.size().y(), 1.5065, 1e-3);
}

TEST(GltfRead, TwoPrimitivesSharingASkinMergeIntoOneMesh) {
  TempDir tmp;
  TetOptions o;
  o.two_primitives = true;
  write_bytes(tmp / "two.glb", skinned_tetrahedron(o).glb());
  const RiggedModel m = load_ok(tmp / "two.glb");
  EXPECT_EQ(m.mesh.num_faces(), 4);
  EXPECT_EQ(m.mesh.num_vertices(), 4);  // the two copies weld into one closed surface
  const TopologyReport r = analyze_topology(m.mesh.F, m.mesh.num_vertices());
  EXPECT_TRUE(r.closed());
  EXPECT_EQ(r.components, 1);
  ASSERT_EQ(m.skeleton.size(), 2);
  EXPECT_EQ(m.weights.rows(), 4);
  EXPECT_TRUE(validate_weights(m.weights).empty());
  ASSERT_EQ(m.clips.size(), 1u);
  EXPECT_EQ(m.clips[0].name, "Bend");
  EXPECT_NEAR(m.clips[0].duration(), 1.0, 1e-12);
  EXPECT_EQ(m.clips[0].channels.size(), 2u);
}

TEST(GltfRead, MeshesOfASecondSkinOverTheSameJointsJoinTheSkeleton) {
  TempDir tmp;
  Doc d = skinned_tetrahedron();
  // A second tetrahedron, shifted along x, bound to a skin that lists only the child joint.
  std::vector<float> p2 = {2, 0, 0, 3, 0, 0, 2, 1, 0, 2, 0, 1};
  const int pos = d.accessor(p2, kFloat, "VEC3", 3, {{"min", {2, 0, 0}}, {"max", {3, 1, 1}}});
  const int jnt = d.accessor(std::vector<std::uint8_t>(16, 0), kUByte, "VEC4", 4);
  const int wgt = d.accessor(std::vector<float>{1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0}, kFloat, "VEC4", 4);
  const int ib = d.accessor(std::vector<float>{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -0.5f, 0, 1}, kFloat, "MAT4", 16);
  d.j["meshes"].push_back({{"primitives", {{{"attributes", {{"POSITION", pos}, {"JOINTS_0", jnt}, {"WEIGHTS_0", wgt}}},
                                            {"indices", d.j["meshes"][0]["primitives"][0]["indices"]}}}}});
  d.j["nodes"].push_back({{"name", "second"}, {"mesh", 1}, {"skin", 1}});
  d.j["scenes"][0]["nodes"].push_back(3);
  d.j["skins"].push_back({{"joints", {2}}, {"inverseBindMatrices", ib}});
  write_bytes(tmp / "skins.glb", d.glb());
  const RiggedModel m = load_ok(tmp / "skins.glb");
  EXPECT_EQ(m.mesh.num_faces(), 8);
  ASSERT_EQ(m.skeleton.size(), 2);
  const int child = m.skeleton.find("child");
  ASSERT_GE(child, 0);
  for (int v = 0; v < m.mesh.num_vertices(); ++v)
    if (m.mesh.V(v, 0) >= 2) EXPECT_DOUBLE_EQ(m.weights.coeff(v, child), 1.0);
  const MatrixX3d rest = pose_vertices(m, rest_pose(m.skeleton));
  EXPECT_LE((rest - m.mesh.V).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(GltfRead, StaticMeshNodesGetTheirWorldTransformBaked) {
  TempDir tmp;
  Doc d;
  const std::vector<float> pos = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const int pa = d.accessor(pos, kFloat, "VEC3", 3, {{"min", {0, 0, 0}}, {"max", {1, 1, 0}}});
  d.j["meshes"] = json::array({{{"primitives", {{{"attributes", {{"POSITION", pa}}}}}}}});
  // The mesh is instanced twice: under a scaled parent, and on its own shifted node.
  d.j["nodes"] = json::array({{{"scale", {2, 2, 2}}, {"children", {1}}},
                              {{"mesh", 0}, {"translation", {0, 0, 1}}},
                              {{"mesh", 0}, {"translation", {10, 0, 0}}}});
  d.j["scenes"] = json::array({{{"nodes", {0, 2}}}});
  write_bytes(tmp / "static.glb", d.glb());
  const RiggedModel m = load_ok(tmp / "static.glb");
  EXPECT_FALSE(m.rigged());
  ASSERT_EQ(m.mesh.num_faces(), 2);
  ASSERT_EQ(m.mesh.num_vertices(), 6);
  EXPECT_EQ(m.mesh.V.row(1), Eigen::RowVector3d(2, 0, 2));   // 2 * ((1,0,0) + (0,0,1))
  EXPECT_EQ(m.mesh.V.row(4), Eigen::RowVector3d(11, 0, 0));  // (1,0,0) + (10,0,0)
  EXPECT_FALSE(m.mesh.has_normals());  // the file has none; the writer computes them
}

TEST(GltfRead, ImagesFromFilesAndDataUrisKeepTheirBytes) {
  TempDir tmp;
  Doc d = skinned_tetrahedron();
  const std::string png = std::string("\x89PNG\r\n\x1a\n", 8) + std::string("not really pixels \0\x01\x02", 21);
  const std::string jpg = std::string("\xFF\xD8\xFF\xE0", 4) + "jpeg-ish bytes";
  write_bytes(tmp / "skin texture.png", png);
  static const char* b64 = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string enc;
  for (size_t i = 0; i < jpg.size(); i += 3) {
    std::uint32_t n = static_cast<unsigned char>(jpg[i]) << 16;
    if (i + 1 < jpg.size()) n |= static_cast<unsigned char>(jpg[i + 1]) << 8;
    if (i + 2 < jpg.size()) n |= static_cast<unsigned char>(jpg[i + 2]);
    enc += b64[(n >> 18) & 63];
    enc += b64[(n >> 12) & 63];
    enc += i + 1 < jpg.size() ? b64[(n >> 6) & 63] : '=';
    enc += i + 2 < jpg.size() ? b64[n & 63] : '=';
  }
  d.j["images"] = json::array({{{"uri", "skin%20texture.png"}}, {{"uri", "data:image/jpeg;base64," + enc}}});
  d.j["textures"] = json::array({{{"source", 1}}});
  d.j["materials"] = json::array({{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}},
                                                             {"baseColorFactor", {0.5, 0.25, 1.0, 1.0}}}}}});
  d.j["meshes"][0]["primitives"][0]["material"] = 0;
  write_bytes(tmp / "m.gltf", d.gltf("m.bin"));
  write_bytes(tmp / "m.bin", d.bin);
  const RiggedModel m = load_ok(tmp / "m.gltf");
  ASSERT_EQ(m.images.size(), 2u);
  EXPECT_EQ(std::string(m.images[0].bytes.begin(), m.images[0].bytes.end()), png);
  EXPECT_EQ(m.images[0].mime_type, "image/png");
  EXPECT_EQ(std::string(m.images[1].bytes.begin(), m.images[1].bytes.end()), jpg);
  EXPECT_EQ(m.images[1].mime_type, "image/jpeg");
  ASSERT_EQ(m.materials.size(), 1u);
  EXPECT_EQ(m.materials[0].base_color_image, 1);
  EXPECT_EQ(m.materials[0].base_color, Eigen::Vector4d(0.5, 0.25, 1.0, 1.0));
  // Without the external image the file is rejected by name.
  fs::remove(tmp / "skin texture.png");
  EXPECT_NE(load_error(tmp / "m.gltf").find("missing external image"), std::string::npos);
}

TEST(GltfRead, InterpolationModesAreKept) {
  TempDir tmp;
  write_bytes(tmp / "t.glb", skinned_tetrahedron().glb());
  const RiggedModel m = load_ok(tmp / "t.glb");
  ASSERT_EQ(m.clips.size(), 1u);
  bool step = false, linear = false;
  for (const auto& ch : m.clips[0].channels) {
    if (!ch.translation.empty()) step = ch.translation.interpolation == Interpolation::Step;
    if (!ch.rotation.empty()) linear = ch.rotation.interpolation == Interpolation::Linear;
  }
  EXPECT_TRUE(step);
  EXPECT_TRUE(linear);
  // STEP holds the first key until the second.
  const auto pose = sample_clip(m.skeleton, m.clips[0], 0.9);
  EXPECT_NEAR(pose[0].t.z(), 0.0, 1e-12);
}

TEST(GltfRead, CubicSplineTracksRoundTrip) {
  TempDir tmp;
  Doc d = skinned_tetrahedron();
  // Rotation keys with in/out tangents: (in, value, out) per key.
  const float s = std::sqrt(0.5f);
  const int out = d.accessor(std::vector<float>{0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0.5f, 0,
                                                0, 0, 0.5f, 0, 0, 0, s, s, 0, 0, 0, 0},
                             kFloat, "VEC4", 4);
  d.j["animations"][0]["samplers"][0]["output"] = out;
  d.j["animations"][0]["samplers"][0]["interpolation"] = "CUBICSPLINE";
  write_bytes(tmp / "cubic.glb", d.glb());
  const RiggedModel a = load_ok(tmp / "cubic.glb");
  ASSERT_EQ(a.clips.size(), 1u);
  const int child = a.skeleton.find("child");
  const JointAnimation* ch = nullptr;
  for (const auto& c : a.clips[0].channels)
    if (c.joint == child) ch = &c;
  ASSERT_NE(ch, nullptr);
  EXPECT_EQ(ch->rotation.interpolation, Interpolation::CubicSpline);
  EXPECT_EQ(ch->rotation.values.size(), 6u);
  ASSERT_TRUE(io::write_glb(a, tmp / "again.glb", 4, true).ok());
  expect_same_model(a, load_ok(tmp / "again.glb"));
}

TEST(GltfRead, NonJointAncestorsFoldIntoTheRootJoint) {
  TempDir tmp;
  TetOptions o;
  o.armature_parent = true;
  write_bytes(tmp / "arm.glb", skinned_tetrahedron(o).glb());
  const RiggedModel m = load_ok(tmp / "arm.glb");
  ASSERT_EQ(m.skeleton.size(), 2);
  // World transform of the child: armature (rotate X by 90, lift 3) * child at (0, 0.5, 0).
  Eigen::Matrix4d A = Eigen::Matrix4d::Identity();
  A.topLeftCorner<3, 3>() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  A(1, 3) = 3;
  Eigen::Matrix4d L = Eigen::Matrix4d::Identity();
  L(1, 3) = 0.5;
  const auto G = rest_global_transforms(m.skeleton);
  EXPECT_LE((G[0] - A).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LE((G[1] - A * L).cwiseAbs().maxCoeff(), 1e-6);
  // The bind matrices match that rest pose, so the mesh stays where it was modelled.
  EXPECT_LE((m.mesh.V.colwise().maxCoeff() - Eigen::RowVector3d(1, 1, 1)).cwiseAbs().maxCoeff(), 1e-6);
  const MatrixX3d rest = pose_vertices(m, rest_pose(m.skeleton));
  EXPECT_LE((rest - m.mesh.V).cwiseAbs().maxCoeff(), 1e-6);
  // The root's STEP translation key (0, 0, 2) is in the armature's frame: (0, 1, 0) in the world.
  const auto pose = sample_clip(m.skeleton, m.clips[0], 1.0);
  EXPECT_LE((pose[0].t - Eigen::Vector3d(0, 1, 0) * 3 - Eigen::Vector3d(0, -2, 0)).norm(), 1e-6);
}

TEST(GltfRead, SmallWeightDeviationsAreRenormalized) {
  TempDir tmp;
  TetOptions o;
  o.weights = {0.995f, 0, 0, 0, 1, 0, 0, 0, 0.6f, 0.4f, 0, 0, 1, 0, 0, 0};
  o.joints = {0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
  write_bytes(tmp / "w.glb", skinned_tetrahedron(o).glb());
  const RiggedModel m = load_ok(tmp / "w.glb");
  EXPECT_TRUE(validate_weights(m.weights, 1e-12).empty());
}

TEST(GltfExtras, MetadataAndLabelsRoundTrip) {
  TempDir tmp;
  RiggedModel a = load_ok(data("rigged_figure/RiggedFigure.glb"));
  a.meta.name = "figure";
  a.meta.character_class = CharacterClass::Humanoid;
  a.meta.unit_scale = 2.5;
  a.meta.metres_per_unit = 0.01;
  a.meta.symmetry = SymmetryPlane{Eigen::Vector3d(1, 0, 0), 0.125, 0.003};
  Part p;
  p.label = "arm.L";
  p.joints = {5, 7, 9};
  p.faces = {0, 1, 2, 10};
  p.boundary_loops = {{3, 4, 5}, {7, 8, 9, 10}};
  a.meta.parts.push_back(p);
  a.skeleton.joints[0].label = "torso";
  a.skeleton.joints[3].label = "head";
  ASSERT_TRUE(io::write_glb(a, tmp / "m.glb", 4, true).ok());
  const RiggedModel b = load_ok(tmp / "m.glb");
  EXPECT_EQ(b.meta.name, "figure");
  EXPECT_EQ(b.meta.character_class, CharacterClass::Humanoid);
  EXPECT_DOUBLE_EQ(b.meta.unit_scale, 2.5);
  EXPECT_DOUBLE_EQ(b.meta.metres_per_unit, 0.01);
  ASSERT_TRUE(b.meta.symmetry.has_value());
  EXPECT_EQ(b.meta.symmetry->normal, Eigen::Vector3d(1, 0, 0));
  EXPECT_DOUBLE_EQ(b.meta.symmetry->offset, 0.125);
  EXPECT_DOUBLE_EQ(b.meta.symmetry->error, 0.003);
  ASSERT_EQ(b.meta.parts.size(), 1u);
  EXPECT_EQ(b.meta.parts[0].label, "arm.L");
  EXPECT_EQ(b.meta.parts[0].joints, p.joints);
  EXPECT_EQ(b.meta.parts[0].faces, p.faces);
  EXPECT_EQ(b.meta.parts[0].boundary_loops, p.boundary_loops);
  EXPECT_EQ(b.skeleton.joints[0].label, "torso");
  EXPECT_EQ(b.skeleton.joints[3].label, "head");
  EXPECT_EQ(b.skeleton.joints[1].label, "");
}

TEST(GltfWrite, PartFacesFollowMaterialGrouping) {
  TempDir tmp;
  RiggedModel a = load_ok(data("rigged_figure/RiggedFigure.glb"));
  // Interleave two materials so that export must reorder the faces.
  a.materials.push_back(Material{"second"});
  a.mesh.FM = Eigen::VectorXi::Zero(a.mesh.num_faces());
  for (int f = 0; f < a.mesh.num_faces(); f += 2) a.mesh.FM[f] = 1;
  Part p;
  p.label = "some";
  p.faces = {0, 1, 5, 6};
  a.meta.parts = {p};
  ASSERT_TRUE(io::write_glb(a, tmp / "m.glb", 4, true).ok());
  const RiggedModel b = load_ok(tmp / "m.glb");
  ASSERT_EQ(b.meta.parts.size(), 1u);
  ASSERT_EQ(b.materials.size(), 2u);
  EXPECT_LE((a.mesh.V - b.mesh.V).cwiseAbs().maxCoeff(), 1e-6);
  for (size_t i = 0; i < p.faces.size(); ++i) {
    const int fa = p.faces[i], fb = b.meta.parts[0].faces[i];
    EXPECT_EQ(a.mesh.F.row(fa), b.mesh.F.row(fb));
    EXPECT_EQ(a.mesh.FM[fa], b.mesh.FM[fb]);
  }
}

TEST(GltfWrite, MoreThanFourInfluencesUseASecondSet) {
  TempDir tmp;
  RiggedModel a = load_ok(data("cesium_man/CesiumMan.glb"));
  // Spread every vertex over six joints.
  std::vector<std::vector<Influence>> rows(a.mesh.num_vertices());
  for (int v = 0; v < a.mesh.num_vertices(); ++v)
    for (int k = 0; k < 6; ++k) rows[v].push_back({(v + 3 * k) % a.skeleton.size(), 1.0 + k + (v % 5)});
  a.weights = make_weights(a.mesh.num_vertices(), a.skeleton.size(), rows);
  normalize_weights(a.weights);
  ASSERT_TRUE(io::write_glb(a, tmp / "six.glb", 8, true).ok());
  const RiggedModel b = load_ok(tmp / "six.glb");
  EXPECT_EQ(max_influences(b.weights), 6);
  EXPECT_LE((dense(a.weights) - dense(b.weights)).cwiseAbs().maxCoeff(), 1e-6);
  const json doc = [&] {
    const std::string bytes = read_bytes(tmp / "six.glb");
    std::uint32_t n = 0;
    std::memcpy(&n, bytes.data() + 12, 4);
    return json::parse(bytes.substr(20, n));
  }();
  EXPECT_TRUE(doc["meshes"][0]["primitives"][0]["attributes"].contains("JOINTS_1"));

  // Capped at four: the four largest survive, renormalized.
  ASSERT_TRUE(io::write_glb(a, tmp / "four.glb", 4, true).ok());
  const RiggedModel c = load_ok(tmp / "four.glb");
  EXPECT_EQ(max_influences(c.weights), 4);
  EXPECT_TRUE(validate_weights(c.weights, 1e-6).empty());
}

TEST(GltfWrite, StaticMeshWithoutNormalsGetsThem) {
  TempDir tmp;
  RiggedModel a;
  a.mesh.V.resize(4, 3);
  a.mesh.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  a.mesh.F.resize(4, 3);
  a.mesh.F << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  ASSERT_TRUE(io::write_glb(a, tmp / "s.glb", 4, true).ok());
  const RiggedModel b = load_ok(tmp / "s.glb");
  EXPECT_FALSE(b.rigged());
  EXPECT_EQ(b.mesh.F, a.mesh.F);
  ASSERT_TRUE(b.mesh.has_normals());
  for (int i = 0; i < b.mesh.N.rows(); ++i) EXPECT_NEAR(b.mesh.N.row(i).norm(), 1.0, 1e-6);
  // Vertex 3's normal points away from the opposite face's centre, i.e. outwards.
  const int n3 = b.mesh.FN(1, 2);
  EXPECT_GT(b.mesh.N.row(n3).dot(Eigen::RowVector3d(1, 1, 1)), 0);
}

TEST(GltfWrite, FailuresLeaveNoFile) {
  TempDir tmp;
  RiggedModel a = load_ok(data("rigged_figure/RiggedFigure.glb"));
  EXPECT_FALSE(io::write_glb(a, tmp / "no_such_dir" / "x.glb", 4, true).ok());
  EXPECT_FALSE(fs::exists(tmp / "no_such_dir"));
  EXPECT_FALSE(io::write_glb(a, tmp / "bad_k.glb", 0, true).ok());
  a.mesh.V(0, 0) = std::numeric_limits<double>::quiet_NaN();
  const Status s = io::write_glb(a, tmp / "nan.glb", 4, true);
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.error().kind, ErrorKind::BadInput);
  EXPECT_TRUE(fs::is_empty(tmp.path()));
}

// ----------------------------------------------------------------------------------------------
// Malformed files, generated here: each fails with one clear line.

TEST(GltfBadInput, ValidTetrahedronLoads) {
  TempDir tmp;
  write_bytes(tmp / "ok.glb", skinned_tetrahedron().glb());
  const RiggedModel m = load_ok(tmp / "ok.glb");
  EXPECT_EQ(m.mesh.num_faces(), 4);
}

TEST(GltfBadInput, TruncatedGlb) {
  TempDir tmp;
  const std::string full = skinned_tetrahedron().glb();
  write_bytes(tmp / "cut.glb", full.substr(0, full.size() / 2));
  EXPECT_NE(load_error(tmp / "cut.glb").find("truncated"), std::string::npos);
  write_bytes(tmp / "tiny.glb", full.substr(0, 7));
  EXPECT_NE(load_error(tmp / "tiny.glb").find("truncated"), std::string::npos);
}

TEST(GltfBadInput, WrongMagic) {
  TempDir tmp;
  std::string bytes = skinned_tetrahedron().glb();
  bytes.replace(0, 4, "glTX");
  write_bytes(tmp / "magic.glb", bytes);
  EXPECT_NE(load_error(tmp / "magic.glb").find("magic"), std::string::npos);
}

TEST(GltfBadInput, IndexOutOfRange) {
  TempDir tmp;
  TetOptions o;
  o.indices[4] = 9;
  write_bytes(tmp / "index.glb", skinned_tetrahedron(o).glb());
  EXPECT_NE(load_error(tmp / "index.glb").find("index 9 >= vertex count 4"), std::string::npos);
}

TEST(GltfBadInput, NanAndInfPositions) {
  TempDir tmp;
  TetOptions o;
  o.positions[4] = std::numeric_limits<float>::quiet_NaN();
  write_bytes(tmp / "nan.glb", skinned_tetrahedron(o).glb());
  EXPECT_NE(load_error(tmp / "nan.glb").find("NaN or Inf"), std::string::npos);
  o.positions[4] = std::numeric_limits<float>::infinity();
  write_bytes(tmp / "inf.glb", skinned_tetrahedron(o).glb());
  EXPECT_NE(load_error(tmp / "inf.glb").find("NaN or Inf"), std::string::npos);
}

TEST(GltfBadInput, MissingExternalBuffer) {
  TempDir tmp;
  Doc d = skinned_tetrahedron();
  write_bytes(tmp / "m.gltf", d.gltf("m.bin"));
  const std::string e = load_error(tmp / "m.gltf");
  EXPECT_NE(e.find("missing external buffer 'm.bin'"), std::string::npos) << e;
  // With the file beside it, the same document loads.
  write_bytes(tmp / "m.bin", d.bin);
  EXPECT_EQ(load_ok(tmp / "m.gltf").mesh.num_faces(), 4);
}

TEST(GltfBadInput, JointIndexOutOfRange) {
  TempDir tmp;
  TetOptions o;
  o.joints[8] = 5;
  write_bytes(tmp / "joint.glb", skinned_tetrahedron(o).glb());
  const std::string e = load_error(tmp / "joint.glb");
  EXPECT_NE(e.find("joint index 5 >= joint count 2"), std::string::npos) << e;
}

TEST(GltfBadInput, WeightsNotSummingToOne) {
  TempDir tmp;
  TetOptions o;
  o.weights[4] = 0.5f;
  write_bytes(tmp / "half.glb", skinned_tetrahedron(o).glb());
  const std::string e = load_error(tmp / "half.glb");
  EXPECT_NE(e.find("skin weights of vertex 1 sum to 0.5"), std::string::npos) << e;
  o.weights[4] = 0.0f;
  write_bytes(tmp / "zero.glb", skinned_tetrahedron(o).glb());
  EXPECT_NE(load_error(tmp / "zero.glb").find("sum to 0"), std::string::npos);
}

TEST(GltfBadInput, AccessorPastItsBufferView) {
  TempDir tmp;
  Doc d = skinned_tetrahedron();
  d.j["accessors"][0]["count"] = 40;
  write_bytes(tmp / "acc.glb", d.glb());
  const std::string e = load_error(tmp / "acc.glb");
  EXPECT_NE(e.find("reads past the end"), std::string::npos) << e;
}

TEST(GltfBadInput, EmptyMeshAndNotGltf) {
  TempDir tmp;
  Doc d = skinned_tetrahedron();
  d.j.erase("meshes");
  d.j["nodes"][0].erase("mesh");
  d.j["nodes"][0].erase("skin");
  write_bytes(tmp / "empty.glb", d.glb());
  EXPECT_NE(load_error(tmp / "empty.glb").find("empty mesh"), std::string::npos);
  write_bytes(tmp / "text.glb", "this is not a model at all\n");
  EXPECT_NE(load_error(tmp / "text.glb").find("magic"), std::string::npos);
  write_bytes(tmp / "broken.gltf", "{\"asset\": {\"version\": \"2.0\"}, ");
  EXPECT_FALSE(load_error(tmp / "broken.gltf").empty());
}

TEST(GltfBadInput, NodeCycle) {
  TempDir tmp;
  Doc d = skinned_tetrahedron();
  d.j["nodes"][2]["children"] = {1};
  write_bytes(tmp / "cycle.glb", d.glb());
  EXPECT_FALSE(load_error(tmp / "cycle.glb").empty());
}

}  // namespace
