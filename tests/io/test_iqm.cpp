// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>

#include "../shared/file_bytes.hpp"
#include "../shared/data_path.hpp"
#include "chimera/core/geometry.hpp"
#include "chimera/core/skinning.hpp"
#include "chimera/core/topology.hpp"
#include "chimera/io/formats.hpp"
#include "chimera/io/load.hpp"

using namespace chimera;
namespace fs = std::filesystem;

namespace {

using chimera_test::data;

fs::path temp_dir(const std::string& name) {
  const fs::path dir = fs::path(testing::TempDir()) / "chimera_iqm" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

using chimera_test::write_bytes;

// Writes IQM v2 files (layout of the IQM developer kit's iqm.txt) for synthetic tests.
struct IqmBuilder {
  struct J { std::string name; int parent; std::array<float, 3> t; std::array<float, 4> r; std::array<float, 3> s; };
  struct P { int parent; std::uint32_t mask; std::array<float, 10> offset, scale; };
  struct A { std::string name; std::uint32_t first, count; float fps; };
  struct M { std::string name, material; std::uint32_t first_vertex, num_vertexes, first_triangle, num_triangles; };
  std::vector<std::array<float, 3>> positions, normals;
  std::vector<std::array<std::uint8_t, 4>> blend_indices, blend_weights;
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::vector<J> joints;
  std::vector<P> poses;
  std::vector<A> anims;
  std::vector<M> meshes;
  std::vector<std::uint16_t> frames;  // num_frames * channels
  std::uint32_t num_frames = 0;

  std::string bytes() const {
    std::string text(1, '\0');
    auto name = [&](const std::string& s) {
      const auto o = static_cast<std::uint32_t>(text.size());
      text += s;
      text += '\0';
      return o;
    };
    std::string body_meshes, body_joints, body_poses, body_anims;
    auto put = [](std::string& out, const auto& v) { out.append(reinterpret_cast<const char*>(&v), sizeof v); };
    for (const auto& m : meshes)
      for (std::uint32_t v : {name(m.name), name(m.material), m.first_vertex, m.num_vertexes, m.first_triangle,
                              m.num_triangles})
        put(body_meshes, v);
    for (const auto& j : joints) {
      put(body_joints, name(j.name));
      put(body_joints, j.parent);
      put(body_joints, j.t);
      put(body_joints, j.r);
      put(body_joints, j.s);
    }
    for (const auto& p : poses) {
      put(body_poses, p.parent);
      put(body_poses, p.mask);
      put(body_poses, p.offset);
      put(body_poses, p.scale);
    }
    for (const auto& a : anims) {
      put(body_anims, name(a.name));
      put(body_anims, a.first);
      put(body_anims, a.count);
      put(body_anims, a.fps);
      put(body_anims, std::uint32_t(0));
    }
    while (text.size() % 4) text += '\0';
    struct Array { std::uint32_t type, format, size; std::string data; };
    std::vector<Array> arrays;
    auto add_array = [&](std::uint32_t type, std::uint32_t format, std::uint32_t size, const auto& values) {
      if (values.empty()) return;
      Array a{type, format, size, {}};
      for (const auto& v : values) put(a.data, v);
      while (a.data.size() % 4) a.data += '\0';
      arrays.push_back(std::move(a));
    };
    add_array(0, 7, 3, positions);
    add_array(2, 7, 3, normals);
    add_array(4, 1, 4, blend_indices);
    add_array(5, 1, 4, blend_weights);
    std::string tris;
    for (const auto& t : triangles) put(tris, t);
    std::string frame_data;
    for (auto f : frames) put(frame_data, f);
    while (frame_data.size() % 4) frame_data += '\0';

    std::uint32_t ofs = 16 + 27 * 4;
    const std::uint32_t ofs_text = ofs; ofs += text.size();
    const std::uint32_t ofs_meshes = ofs; ofs += body_meshes.size();
    const std::uint32_t ofs_va = ofs; ofs += 20 * arrays.size();
    std::string va_table, va_data;
    for (const auto& a : arrays) {
      for (std::uint32_t v : {a.type, 0u, a.format, a.size, std::uint32_t(ofs + va_data.size())}) put(va_table, v);
      va_data += a.data;
    }
    ofs += va_data.size();
    const std::uint32_t ofs_tris = ofs; ofs += tris.size();
    const std::uint32_t ofs_joints = ofs; ofs += body_joints.size();
    const std::uint32_t ofs_poses = ofs; ofs += body_poses.size();
    const std::uint32_t ofs_anims = ofs; ofs += body_anims.size();
    const std::uint32_t ofs_frames = ofs; ofs += frame_data.size();
    std::uint32_t channels = 0;
    for (const auto& p : poses) channels += __builtin_popcount(p.mask & 0x3ff);
    auto n = [](const auto& v) { return static_cast<std::uint32_t>(v.size()); };
    const std::uint32_t h[27] = {2, ofs, 0, n(text), ofs_text, n(meshes), ofs_meshes,
                                 n(arrays), n(positions), ofs_va, n(triangles), ofs_tris, 0,
                                 n(joints), ofs_joints, n(poses), ofs_poses, n(anims), ofs_anims,
                                 num_frames, channels, ofs_frames, 0, 0, 0, 0, 0};
    std::string out("INTERQUAKEMODEL\0", 16);
    out.append(reinterpret_cast<const char*>(h), sizeof h);
    out += text + body_meshes + va_table + va_data + tris + body_joints + body_poses + body_anims + frame_data;
    EXPECT_EQ(out.size(), ofs);
    return out;
  }
};

const double kS = std::sqrt(0.5);

// A triangular prism standing on the Z-up ground (z = 0..2): the bottom cap follows the root joint,
// the top cap a child joint at z = 1. Faces are written clockwise seen from outside when `cw`,
// with outward normals, so the reader has to reverse them.
IqmBuilder prism(bool cw) {
  IqmBuilder b;
  const float xy[3][2] = {{0, 0}, {1, 0}, {0, 1}};
  for (int z : {0, 2})
    for (auto& p : xy) {
      b.positions.push_back({p[0], p[1], float(z)});
      b.blend_indices.push_back({std::uint8_t(z ? 1 : 0), 0, 0, 0});
      b.blend_weights.push_back({255, 0, 0, 0});
    }
  // Outward-ish normals (good enough for a sign test): away from the centroid.
  for (const auto& p : b.positions) {
    Eigen::Vector3f n(p[0] - 1.f / 3, p[1] - 1.f / 3, p[2] - 1.f);
    n.normalize();
    b.normals.push_back({n.x(), n.y(), n.z()});
  }
  std::vector<std::array<std::uint32_t, 3>> ccw = {{0, 2, 1}, {3, 4, 5}, {0, 1, 4}, {0, 4, 3},
                                                   {1, 2, 5}, {1, 5, 4}, {2, 0, 3}, {2, 3, 5}};
  for (auto t : ccw) b.triangles.push_back(cw ? std::array<std::uint32_t, 3>{t[0], t[2], t[1]} : t);
  b.meshes.push_back({"Prism", "skin.png", 0, 6, 0, 8});
  b.joints.push_back({"root", -1, {0, 0, 0}, {0, 0, 0, 1}, {1, 1, 1}});
  b.joints.push_back({"child", 0, {0, 0, 1}, {0, 0, 0, 1}, {1, 1, 1}});
  return b;
}

// Poses for prism's joints over two frames: the root translates by (0, 3, 0) and the child turns
// 90 degrees about X (both in the file's Z-up frame).
void add_bend(IqmBuilder& b, const std::string& name) {
  IqmBuilder::P root{-1, 0x7, {0, 0, 0, 0, 0, 0, 1, 1, 1, 1}, {0.001f, 0.003f, 0.001f, 0, 0, 0, 0, 0, 0, 0}};
  IqmBuilder::P child{0, 0x78, {0, 0, 1, 0, 0, 0, 1, 1, 1, 1}, {}};
  child.scale[3] = float(kS / 1000);
  child.scale[6] = float((kS - 1) / 1000);
  b.poses = {root, child};
  b.num_frames = 2;
  b.frames = {0, 0, 0, 0, 0, 0, 0,  // frame 0: rest
              0, 1000, 0, 1000, 0, 0, 1000};
  b.anims.push_back({name, 0, 2, 10.0f});
}

std::string iqm_error(const fs::path& p) {
  auto r = io::read_iqm(p, true);
  EXPECT_FALSE(r.ok()) << p << " was accepted";
  if (r.ok()) return "";
  EXPECT_EQ(r.error().kind, ErrorKind::BadInput) << r.error().what();
  EXPECT_EQ(r.error().what().find('\n'), std::string::npos);
  return r.error().message;
}

// Fraction of faces whose geometric normal agrees with the mean of its corner normals.
double winding_agreement(const Mesh& m) {
  const MatrixX3d fn = face_normals(m.V, m.F);
  int agree = 0, total = 0;
  for (int f = 0; f < m.num_faces(); ++f) {
    if (fn.row(f).squaredNorm() == 0) continue;
    const Eigen::RowVector3d vn = m.N.row(m.FN(f, 0)) + m.N.row(m.FN(f, 1)) + m.N.row(m.FN(f, 2));
    agree += fn.row(f).dot(vn) > 0;
    ++total;
  }
  return double(agree) / total;
}

// Poses every clip at its middle and checks that linear blend skinning stays plausible: rigid
// parts keep their edge lengths, nothing flies off, something moves.
void expect_plausible_posing(const RiggedModel& m) {
  const double diag = bounding_box(m.mesh.V).diagonal();
  EXPECT_TRUE(pose_vertices(m, rest_pose(m.skeleton)).isApprox(m.mesh.V, 1e-9));
  for (const auto& c : m.clips) {
    const MatrixX3d P = pose_vertices(m, sample_clip(m.skeleton, c, 0.5 * c.duration()));
    double moved = 0;
    for (int v = 0; v < P.rows(); ++v) {
      const double d = (P.row(v) - m.mesh.V.row(v)).norm();
      EXPECT_LE(d, 2 * diag) << c.name << " vertex " << v;
      if (d > 2 * diag) return;
      moved = std::max(moved, d);
    }
    if (c.duration() > 0) EXPECT_GT(moved, 1e-3 * diag) << c.name;
    std::vector<double> ratio;
    for (int f = 0; f < m.mesh.num_faces(); ++f)
      for (int k = 0; k < 3; ++k) {
        const int a = m.mesh.F(f, k), b = m.mesh.F(f, (k + 1) % 3);
        const double rest = (m.mesh.V.row(a) - m.mesh.V.row(b)).norm();
        if (rest > 0) ratio.push_back((P.row(a) - P.row(b)).norm() / rest);
      }
    std::nth_element(ratio.begin(), ratio.begin() + ratio.size() / 2, ratio.end());
    EXPECT_NEAR(ratio[ratio.size() / 2], 1.0, 0.05) << c.name;
  }
}

}  // namespace

TEST(Iqm, FrankieWithSiblingAnimations) {
  auto r = io::read_iqm(data("frankie/Frankie.iqm"), true);
  ASSERT_TRUE(r.ok()) << r.error().what();
  const RiggedModel& m = *r;
  EXPECT_EQ(m.skeleton.size(), 52);
  EXPECT_EQ(m.mesh.num_faces(), 4794);
  EXPECT_EQ(m.mesh.num_vertices(), 2746);
  EXPECT_EQ(validate_skeleton(m.skeleton), "");
  EXPECT_EQ(validate_model(m), "");
  // Every vertex weighted: rows of one.
  EXPECT_EQ(validate_weights(m.weights, 1e-9), "");
  for (int v = 0; v < m.weights.rows(); ++v) ASSERT_GT(m.weights.row(v).nonZeros(), 0) << v;
  EXPECT_LE(max_influences(m.weights), 4);

  // One clip per animation file named in iqm.cfg, 24 fps, one key per frame.
  ASSERT_EQ(m.clips.size(), 12u);
  std::set<std::string> names;
  for (const auto& c : m.clips) names.insert(c.name);
  EXPECT_EQ(names.size(), 12u);
  const std::pair<const char*, int> frames[] = {
      {"Frankie_Idle1", 257}, {"Frankie_Run", 19}, {"Frankie_WalkBack", 96}, {"Frankie_Turn.L", 13},
      {"Frankie_Turn.R", 13}, {"Frankie_Glide", 13}, {"Frankie_Falling", 12}, {"Frankie_Kick", 24},
      {"Frankie_Pick", 9},    {"Frankie_Blink", 26}, {"Frankie_Death1", 109}, {"Frankie_Drowning", 237}};
  for (auto [name, n] : frames) {
    const Clip* c = m.find_clip(name);
    ASSERT_NE(c, nullptr) << name;
    EXPECT_NEAR(c->duration(), (n - 1) / 24.0, 1e-9) << name;  // keys at frame / 24
    EXPECT_EQ(c->channels.size(), 52u) << name;
    EXPECT_EQ(c->channels[0].rotation.times.size(), static_cast<size_t>(n)) << name;
    EXPECT_EQ(validate_clip(*c, m.skeleton.size()), "") << name;
  }

  // Textures from iqmskin: Body's JPEG and Tail's PNG, the <compress:2> prefix stripped.
  ASSERT_EQ(m.materials.size(), 2u);
  ASSERT_EQ(m.images.size(), 2u);
  for (const auto& mat : m.materials) {
    ASSERT_GE(mat.base_color_image, 0) << mat.name;
    const Image& img = m.images[mat.base_color_image];
    EXPECT_EQ(img.mime_type, mat.name == "Body" ? "image/jpeg" : "image/png") << mat.name;
    EXPECT_EQ(img.bytes.size(), fs::file_size(data("frankie") / img.name));
  }
  ASSERT_EQ(m.mesh.FM.size(), m.mesh.num_faces());
  EXPECT_EQ((m.mesh.FM.array() == 0).count(), 1530);  // Tail

  EXPECT_GT(winding_agreement(m.mesh), 0.95);
  expect_plausible_posing(m);
}

TEST(Iqm, FrankieWeldsAndLoads) {
  auto r = io::load_model(data("frankie/Frankie.iqm"));
  ASSERT_TRUE(r.ok()) << r.error().what();
  EXPECT_EQ(r->mesh.num_vertices(), 2456);
  EXPECT_EQ(r->clips.size(), 12u);
  const auto t = analyze_topology(r->mesh.F, r->mesh.num_vertices());
  EXPECT_EQ(t.boundary_edges, 96);
  EXPECT_EQ(t.components, 11);
  EXPECT_EQ(t.inconsistent_edges, 0);

  io::LoadOptions no_siblings;
  no_siblings.sibling_animations = false;
  auto bare = io::load_model(data("frankie/Frankie.iqm"), no_siblings);
  ASSERT_TRUE(bare.ok()) << bare.error().what();
  EXPECT_TRUE(bare->clips.empty());
}

TEST(Iqm, SnoutX10kWithSiblingAnimations) {
  auto r = io::read_iqm(data("snoutx10k/snoutx10k.iqm"), true);
  ASSERT_TRUE(r.ok()) << r.error().what();
  const RiggedModel& m = *r;
  EXPECT_EQ(m.skeleton.size(), 75);
  EXPECT_EQ(m.mesh.num_faces(), 3520);
  EXPECT_EQ(m.mesh.num_vertices(), 2451);
  EXPECT_EQ(validate_model(m), "");
  for (int v = 0; v < m.weights.rows(); ++v) ASSERT_GT(m.weights.row(v).nonZeros(), 0) << v;
  // The 12 shipped animation files (punch's iqmanim line is commented out but the file ships).
  ASSERT_EQ(m.clips.size(), 12u);
  const std::pair<const char*, int> frames[] = {{"idle", 101}, {"forward", 78}, {"backward", 78}, {"left", 78},
                                                {"right", 78}, {"jump", 1},     {"punch", 26},    {"taunt", 40},
                                                {"win", 20},   {"swim", 20},    {"dying", 26},    {"pain", 20}};
  for (auto [name, n] : frames) {
    const Clip* c = m.find_clip(name);
    ASSERT_NE(c, nullptr) << name;
    EXPECT_NEAR(c->duration(), (n - 1) / 24.0, 1e-9) << name;
  }
  ASSERT_EQ(m.images.size(), 2u);
  for (const auto& img : m.images) EXPECT_EQ(img.mime_type, "image/jpeg");

  // Converted to +Y up: a humanoid standing on y = 0, ~8 units tall (file z 0..8), head above
  // the hips; its T-pose arms span file y, now z.
  const Box box = bounding_box(m.mesh.V);
  EXPECT_NEAR(box.min.y(), 0.0, 0.01);
  EXPECT_NEAR(box.max.y(), 7.99, 0.01);
  EXPECT_NEAR(box.size().z(), 10.03, 0.01);
  const auto g = rest_global_transforms(m.skeleton);
  EXPECT_GT(g[m.skeleton.find("Head")](1, 3), g[m.skeleton.find("Hips")](1, 3) + 1.0);

  EXPECT_GT(winding_agreement(m.mesh), 0.95);
  expect_plausible_posing(m);

  // Walking forward moves the feet, and the body keeps standing (head above hips mid-walk).
  const Clip* fwd = m.find_clip("forward");
  const auto gp = global_transforms(m.skeleton, sample_clip(m.skeleton, *fwd, 0.5 * fwd->duration()));
  EXPECT_GT(gp[m.skeleton.find("Head")](1, 3), gp[m.skeleton.find("Hips")](1, 3) + 1.0);
}

TEST(Iqm, SnoutX10kLoadsOpen) {
  auto r = io::load_model(data("snoutx10k/snoutx10k.iqm"));
  ASSERT_TRUE(r.ok()) << r.error().what();
  // load_model welds bit-identical positions: 1812 distinct ones in the file.
  EXPECT_EQ(r->mesh.num_vertices(), 1812);
  auto t = analyze_topology(r->mesh.F, r->mesh.num_vertices());
  EXPECT_FALSE(t.closed());
  EXPECT_EQ(t.boundary_edges, 110);
  EXPECT_EQ(t.nonmanifold_edges, 2);
  // SOURCE.txt's figures (1805 vertices, 86 border edges, 10 components) close 7 more seams that
  // are apart by less than 1e-5.
  Mesh welded = r->mesh;
  weld_vertices(welded, 1e-5);
  EXPECT_EQ(welded.num_vertices(), 1805);
  t = analyze_topology(welded.F, welded.num_vertices());
  EXPECT_EQ(t.boundary_edges, 86);
  EXPECT_EQ(t.components, 10);
}

TEST(Iqm, StandaloneClipsMatchSiblingClips) {
  auto base = io::read_iqm(data("frankie/Frankie.iqm"), true);
  ASSERT_TRUE(base.ok()) << base.error().what();
  auto clips = io::read_iqm_clips(data("frankie/Frankie_Run.iqm"), base->skeleton);
  ASSERT_TRUE(clips.ok()) << clips.error().what();
  ASSERT_EQ(clips->size(), 1u);
  const Clip* sib = base->find_clip("Frankie_Run");
  ASSERT_NE(sib, nullptr);
  for (double t : {0.0, 0.2, 0.5, 0.75}) {
    const auto a = sample_clip(base->skeleton, (*clips)[0], t), b = sample_clip(base->skeleton, *sib, t);
    for (int j = 0; j < base->skeleton.size(); ++j) {
      EXPECT_TRUE(a[j].t.isApprox(b[j].t, 1e-12));
      EXPECT_NEAR(std::abs(a[j].r.dot(b[j].r)), 1.0, 1e-12);
    }
  }
  // Explicit --anims style attachment gives a second, uniquely named copy.
  io::LoadOptions o;
  o.extra_clips = {data("frankie/Frankie_Run.iqm")};
  auto m = io::load_model(data("frankie/Frankie.iqm"), o);
  ASSERT_TRUE(m.ok()) << m.error().what();
  EXPECT_EQ(m->clips.size(), 13u);
  // Poses of a 75-joint animation do not fit Frankie's 52 joints.
  auto wrong = io::read_iqm_clips(data("snoutx10k/idle.md5anim.iqm"), base->skeleton);
  ASSERT_FALSE(wrong.ok());
  EXPECT_NE(wrong.error().message.find("75 poses"), std::string::npos) << wrong.error().message;
}

TEST(Iqm, SyntheticPrismIsConvertedAndReoriented) {
  for (bool cw : {false, true}) {
    const fs::path dir = temp_dir(cw ? "cw" : "ccw");
    IqmBuilder b = prism(cw);
    add_bend(b, "bend");
    write_bytes(dir / "prism.iqm", b.bytes());
    auto r = io::read_iqm(dir / "prism.iqm", true);
    ASSERT_TRUE(r.ok()) << r.error().what();
    const RiggedModel& m = *r;
    EXPECT_EQ(validate_model(m), "");
    // Z-up (x, y, z) becomes Y-up (x, z, -y).
    EXPECT_TRUE(m.mesh.V.row(4).isApprox(Eigen::RowVector3d(1, 2, 0)));
    EXPECT_TRUE(m.mesh.V.row(5).isApprox(Eigen::RowVector3d(0, 2, -1)));
    EXPECT_NEAR(signed_volume(m.mesh.V, m.mesh.F), 1.0, 1e-6) << (cw ? "clockwise" : "counter-clockwise");
    EXPECT_DOUBLE_EQ(winding_agreement(m.mesh), 1.0);
    EXPECT_TRUE(analyze_topology(m.mesh.F, m.mesh.num_vertices()).closed());
    EXPECT_TRUE(m.images.empty());  // skin.png is not there: skipped silently
    ASSERT_EQ(m.materials.size(), 1u);
    EXPECT_EQ(m.materials[0].base_color_image, -1);

    ASSERT_EQ(m.clips.size(), 1u);
    const Clip& c = m.clips[0];
    EXPECT_EQ(c.name, "bend");
    EXPECT_NEAR(c.duration(), 0.1, 1e-9);
    EXPECT_TRUE(pose_vertices(m, sample_clip(m.skeleton, c, 0.0)).isApprox(m.mesh.V, 1e-6));
    // Frame 1: the child turns the top (file (0,0,2) -> (0,-1,1)) and the root moves by file
    // (0,3,0); in our frame the top vertex lands at (0,1,1) + (0,0,-3).
    const MatrixX3d P = pose_vertices(m, sample_clip(m.skeleton, c, 0.1));
    EXPECT_TRUE(P.row(3).isApprox(Eigen::RowVector3d(0, 1, -2), 1e-5)) << P.row(3);
    EXPECT_TRUE(P.row(0).isApprox(Eigen::RowVector3d(0, 0, -3), 1e-5)) << P.row(0);
  }
}

TEST(Iqm, CfgNamesTexturesAndAnimationFiles) {
  const fs::path dir = temp_dir("cfg");
  IqmBuilder b = prism(false);
  write_bytes(dir / "prism.iqm", b.bytes());
  // Animation-only files: one mapped by index (no joints), one by joint name.
  IqmBuilder by_index;
  add_bend(by_index, "");
  write_bytes(dir / "bend_index.iqm", by_index.bytes());
  IqmBuilder by_name;
  by_name.joints = b.joints;
  add_bend(by_name, "bend");
  write_bytes(dir / "bend_name.iqm", by_name.bytes());
  const std::string png("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16);
  write_bytes(dir / "prism_skin.png", png);
  write_bytes(dir / "model.cfg",
              "iqmload \"prism.iqm\"\n"
              "iqmskin Prism \"<compress:2><dds>prism_skin.png\" \"mask.png\" // comment\n"
              "iqmanim \"idle\" \"bend_index.iqm\" 0 -1\n"
              "iqmanim \"other\" \"bend_index.iqm\"\n"
              "iqmanim \"missing\" \"not_here.iqm\"\n"
              "  //iqmanim \"walk\" \"bend_name.iqm\" 10\n");
  auto r = io::read_iqm(dir / "prism.iqm", true);
  ASSERT_TRUE(r.ok()) << r.error().what();
  ASSERT_EQ(r->images.size(), 1u);
  EXPECT_EQ(r->images[0].mime_type, "image/png");
  EXPECT_EQ(r->materials[0].base_color_image, 0);
  ASSERT_EQ(r->clips.size(), 2u);
  EXPECT_EQ(r->clips[0].name, "bend_index");  // unnamed anim: the file stem
  EXPECT_EQ(r->clips[1].name, "bend");
  const auto a = sample_clip(r->skeleton, r->clips[0], 0.1), c = sample_clip(r->skeleton, r->clips[1], 0.1);
  for (int j = 0; j < 2; ++j) EXPECT_TRUE(a[j].matrix().isApprox(c[j].matrix(), 1e-12));

  auto bare = io::read_iqm(dir / "prism.iqm", false);
  ASSERT_TRUE(bare.ok());
  EXPECT_TRUE(bare->clips.empty());
  EXPECT_EQ(bare->images.size(), 1u);

  // A broken animation file named by the .cfg is an error that names that file.
  write_bytes(dir / "bend_index.iqm", by_index.bytes().substr(0, 200));
  auto broken = io::read_iqm(dir / "prism.iqm", true);
  ASSERT_FALSE(broken.ok());
  EXPECT_NE(broken.error().file.find("bend_index.iqm"), std::string::npos) << broken.error().what();
}

TEST(Iqm, BadInputIsRejectedWithOneLine) {
  const fs::path dir = temp_dir("bad");
  const std::string good = prism(false).bytes();
  auto write = [&](const std::string& name, const std::string& bytes) {
    write_bytes(dir / name, bytes);
    return dir / name;
  };
  auto patch_u32 = [&](std::string s, std::size_t ofs, std::uint32_t v) {
    std::memcpy(&s[ofs], &v, 4);
    return s;
  };
  const std::size_t h = 16;  // header fields start after the magic, 4 bytes each
  EXPECT_NE(iqm_error(write("magic.iqm", "INTERQUAKEMODEX" + good.substr(15))).find("magic"), std::string::npos);
  EXPECT_NE(iqm_error(write("short.iqm", good.substr(0, 40))).find("truncated"), std::string::npos);
  EXPECT_NE(iqm_error(write("cut.iqm", good.substr(0, good.size() - 10))).find("truncated"), std::string::npos);
  EXPECT_NE(iqm_error(write("v1.iqm", patch_u32(good, h + 0, 1))).find("version 1"), std::string::npos);
  // A header that lies: more triangles than the file holds.
  EXPECT_NE(iqm_error(write("lying.iqm", patch_u32(good, h + 10 * 4, 1000))).find("outside"), std::string::npos);
  EXPECT_NE(iqm_error(write("ofs.iqm", patch_u32(good, h + 14 * 4, 0xfffffff0u))).find("outside"), std::string::npos);

  IqmBuilder b = prism(false);
  b.triangles[3][1] = 6;
  EXPECT_NE(iqm_error(write("index.iqm", b.bytes())).find("uses vertex 6 of 6"), std::string::npos);
  b = prism(false);
  b.positions[2][1] = NAN;
  EXPECT_NE(iqm_error(write("nan.iqm", b.bytes())).find("NaN"), std::string::npos);
  b = prism(false);
  b.positions[2][1] = INFINITY;
  EXPECT_NE(iqm_error(write("inf.iqm", b.bytes())).find("Inf"), std::string::npos);
  b = prism(false);
  b.blend_indices[1][0] = 2;
  EXPECT_NE(iqm_error(write("joint.iqm", b.bytes())).find("joint 2 of 2"), std::string::npos);
  b = prism(false);
  b.joints[1].parent = 1;
  EXPECT_NE(iqm_error(write("parent.iqm", b.bytes())).find("parent"), std::string::npos);
  b = prism(false);
  b.joints[1].r = {0, NAN, 0, 1};
  EXPECT_NE(iqm_error(write("jnan.iqm", b.bytes())).find("NaN"), std::string::npos);
  b = prism(false);
  b.meshes[0].num_triangles = 9;
  EXPECT_NE(iqm_error(write("mesh.iqm", b.bytes())).find("beyond"), std::string::npos);
  b = prism(false);
  add_bend(b, "bend");
  b.anims[0].count = 3;
  EXPECT_NE(iqm_error(write("frames.iqm", b.bytes())).find("frames beyond"), std::string::npos);
  b = prism(false);
  add_bend(b, "bend");
  b.poses[1].offset[4] = NAN;
  EXPECT_NE(iqm_error(write("posenan.iqm", b.bytes())).find("NaN"), std::string::npos);
  b = prism(false);
  add_bend(b, "bend");
  b.frames.pop_back();
  b.frames.pop_back();  // keep 4-byte alignment; the header now over-promises frame data
  EXPECT_NE(iqm_error(write("framedata.iqm", b.bytes())).find("outside"), std::string::npos);
  // No frame channels, so no frame bytes: the frame count alone must not make us allocate.
  b = prism(false);
  add_bend(b, "bend");
  for (auto& p : b.poses) p.mask = 0;
  b.frames.clear();
  b.num_frames = 0xfffffff0u;
  b.anims[0].count = b.num_frames;
  EXPECT_NE(iqm_error(write("manyframes.iqm", b.bytes())).find("implausible"), std::string::npos);
  IqmBuilder anim;
  add_bend(anim, "bend");
  EXPECT_NE(iqm_error(write("animonly.iqm", anim.bytes())).find("animation-only"), std::string::npos);

  // Animation files that do not fit the skeleton.
  auto model = io::read_iqm(write("ok.iqm", good), false);
  ASSERT_TRUE(model.ok()) << model.error().what();
  anim.poses.push_back(anim.poses[1]);
  anim.poses[2].mask = 0;
  auto count = io::read_iqm_clips(write("three.iqm", anim.bytes()), model->skeleton);
  ASSERT_FALSE(count.ok());
  EXPECT_NE(count.error().message.find("3 poses for a skeleton of 2 joints"), std::string::npos) << count.error().message;
  IqmBuilder strangers;
  add_bend(strangers, "bend");
  strangers.joints = {{"a", -1, {0, 0, 0}, {0, 0, 0, 1}, {1, 1, 1}}, {"b", 0, {0, 0, 0}, {0, 0, 0, 1}, {1, 1, 1}}};
  auto names = io::read_iqm_clips(write("strangers.iqm", strangers.bytes()), model->skeleton);
  ASSERT_FALSE(names.ok());
  EXPECT_NE(names.error().message.find("no joint"), std::string::npos);

  const fs::path corpus = fs::path(CHIMERA_TEST_DIR) / "data/bad";
  if (fs::exists(corpus / "truncated.iqm")) {
    auto t = io::load_model(corpus / "truncated.iqm");
    ASSERT_FALSE(t.ok());
    EXPECT_NE(t.error().message.find("truncated"), std::string::npos) << t.error().message;
  }
  if (fs::exists(corpus / "accepted/tetrahedron.iqm")) {
    auto t = io::load_model(corpus / "accepted/tetrahedron.iqm");
    ASSERT_TRUE(t.ok()) << t.error().what();
    EXPECT_EQ(t->skeleton.size(), 1);
    EXPECT_TRUE(t->mesh.V.row(3).isApprox(Eigen::RowVector3d(0, 1, 0)));  // file (0, 0, 1)
    EXPECT_GT(signed_volume(t->mesh.V, t->mesh.F), 0.0);
  }
}
