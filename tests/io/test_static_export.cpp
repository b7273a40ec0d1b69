// SPDX-License-Identifier: GPL-3.0-or-later
// OBJ, binary STL and 3MF output read back independently of the writers.
#include <gtest/gtest.h>
#include <zip.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <unistd.h>

#include "chimera/core/geometry.hpp"
#include "chimera/core/topology.hpp"
#include "chimera/io/formats.hpp"
#include "chimera/io/load.hpp"
#include "chimera/io/save.hpp"
#include "chimera/io/threemf.hpp"

using namespace chimera;
namespace fs = std::filesystem;

namespace {

// An axis-aligned box [0,sx] x [0,sy] x [0,sz] as 12 outward-oriented triangles on 8 vertices.
Mesh box(double sx = 1, double sy = 1, double sz = 1, Eigen::Vector3d origin = Eigen::Vector3d::Zero()) {
  Mesh m;
  m.V.resize(8, 3);
  m.V << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1;
  for (int v = 0; v < 8; ++v) m.V.row(v) = (m.V.row(v).array() * Eigen::RowVector3d(sx, sy, sz).array()).matrix() + origin.transpose();
  m.F.resize(12, 3);
  m.F << 0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4, 1, 2, 6, 1, 6, 5, 2, 3, 7, 2, 7, 6, 3, 0, 4, 3, 4, 7;
  return m;
}

RiggedModel model_of(Mesh m) {
  RiggedModel r;
  r.mesh = std::move(m);
  r.meta.name = "cube";
  return r;
}

// One directory per process, removed when the tests end.
struct ScratchDir {
  fs::path path = fs::temp_directory_path() / ("chimera_static_" + std::to_string(::getpid()));
  ScratchDir() { fs::create_directories(path); }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

fs::path scratch(const std::string& name) {
  static ScratchDir dir;
  return dir.path / name;
}

struct StlRead {
  Mesh mesh;                    // unwelded: 3 vertices per facet
  std::vector<Eigen::Vector3d> normals;
  std::string header;
};

// A binary STL parsed by hand: 80-byte header, count, 50 bytes per facet.
StlRead read_binary_stl(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  StlRead r;
  EXPECT_GE(bytes.size(), 84u);
  r.header = bytes.substr(0, 80);
  std::uint32_t n = 0;
  std::memcpy(&n, bytes.data() + 80, 4);
  EXPECT_EQ(bytes.size(), 84u + 50u * n);
  r.mesh.V.resize(3 * n, 3);
  r.mesh.F.resize(n, 3);
  for (std::uint32_t f = 0; f < n; ++f) {
    float x[12];
    std::memcpy(x, bytes.data() + 84 + 50 * f, 48);
    r.normals.emplace_back(x[0], x[1], x[2]);
    for (int c = 0; c < 3; ++c) {
      r.mesh.V.row(3 * f + c) << x[3 + 3 * c], x[4 + 3 * c], x[5 + 3 * c];
      r.mesh.F(f, c) = static_cast<int>(3 * f + c);
    }
  }
  return r;
}

std::string zip_entry(const fs::path& p, const char* name) {
  int err = 0;
  zip_t* za = zip_open(p.c_str(), ZIP_RDONLY, &err);
  if (!za) return {};
  std::string out;
  zip_stat_t st;
  if (zip_stat(za, name, 0, &st) == 0) {
    zip_file_t* f = zip_fopen(za, name, 0);
    if (f) {
      out.resize(st.size);
      const auto got = zip_fread(f, out.data(), st.size);
      out.resize(got < 0 ? 0 : static_cast<size_t>(got));
      zip_fclose(f);
    }
  }
  zip_close(za);
  return out;
}

struct ThreeMfObject {
  std::string name;
  Mesh mesh;
};

// The <object> elements of a 3MF model part, parsed with regular expressions (the writer's layout
// is not assumed: attributes are found by name).
std::vector<ThreeMfObject> parse_3mf_objects(const std::string& xml) {
  std::vector<ThreeMfObject> out;
  const std::regex object_re(R"(<object\b([^>]*)>([\s\S]*?)</object>)");
  const std::regex name_re(R"(\bname="([^"]*)\")");
  const std::regex vertex_re(R"(<vertex\b[^>]*\bx="([^"]+)\"[^>]*\by="([^"]+)\"[^>]*\bz="([^"]+)\"[^>]*/>)");
  const std::regex tri_re(R"(<triangle\b[^>]*\bv1="(\d+)\"[^>]*\bv2="(\d+)\"[^>]*\bv3="(\d+)\"[^>]*/>)");
  for (std::sregex_iterator it(xml.begin(), xml.end(), object_re), end; it != end; ++it) {
    ThreeMfObject o;
    const std::string attrs = (*it)[1], body = (*it)[2];
    std::smatch nm;
    if (std::regex_search(attrs, nm, name_re)) o.name = nm[1];
    std::vector<Eigen::Vector3d> v;
    std::vector<Eigen::Vector3i> t;
    for (std::sregex_iterator vi(body.begin(), body.end(), vertex_re); vi != end; ++vi)
      v.emplace_back(std::stod((*vi)[1]), std::stod((*vi)[2]), std::stod((*vi)[3]));
    for (std::sregex_iterator ti(body.begin(), body.end(), tri_re); ti != end; ++ti)
      t.emplace_back(std::stoi((*ti)[1]), std::stoi((*ti)[2]), std::stoi((*ti)[3]));
    o.mesh.V.resize(static_cast<long>(v.size()), 3);
    for (size_t i = 0; i < v.size(); ++i) o.mesh.V.row(static_cast<long>(i)) = v[i].transpose();
    o.mesh.F.resize(static_cast<long>(t.size()), 3);
    for (size_t i = 0; i < t.size(); ++i) o.mesh.F.row(static_cast<long>(i)) = t[i].transpose();
    out.push_back(std::move(o));
  }
  return out;
}

void expect_closed(const Mesh& welded) {
  const auto r = analyze_topology(welded.F, welded.num_vertices());
  EXPECT_TRUE(r.closed());
  EXPECT_TRUE(r.manifold());
  EXPECT_TRUE(r.oriented());
  EXPECT_EQ(r.components, 1);
}

}  // namespace

TEST(StaticExport, StlCubeHasTwelveUnitNormalFacetsAndVolumeOne) {
  const fs::path p = scratch("cube.stl");
  ASSERT_TRUE(io::write_stl(model_of(box()), p).ok());
  StlRead r = read_binary_stl(p);
  EXPECT_NE(r.header.rfind("solid", 0), 0u);  // would be taken for ASCII STL
  ASSERT_EQ(r.mesh.num_faces(), 12);
  const MatrixX3d fn = face_normals(r.mesh.V, r.mesh.F);
  for (int f = 0; f < 12; ++f) {
    EXPECT_NEAR(r.normals[f].norm(), 1.0, 1e-6);
    EXPECT_GT(r.normals[f].dot(fn.row(f).transpose()), 0.999);  // agrees with the winding
  }
  weld_vertices(r.mesh, 0.0);
  EXPECT_EQ(r.mesh.num_vertices(), 8);
  expect_closed(r.mesh);
  EXPECT_NEAR(signed_volume(r.mesh.V, r.mesh.F), 1.0, 1e-6);
}

TEST(StaticExport, StlReadsBackThroughAssimp) {
  const fs::path p = scratch("cube_assimp.stl");
  ASSERT_TRUE(io::write_stl(model_of(box(2, 3, 4)), p).ok());
  auto r = io::load_model(p);
  ASSERT_TRUE(r.ok()) << r.error().what();
  EXPECT_EQ(r->mesh.num_faces(), 12);
  EXPECT_EQ(r->mesh.num_vertices(), 8);
  expect_closed(r->mesh);
  EXPECT_NEAR(signed_volume(r->mesh.V, r->mesh.F), 24.0, 1e-5);
}

TEST(StaticExport, ThreeMfCubeParsesToTwelveClosedTriangles) {
  const fs::path p = scratch("cube.3mf");
  ASSERT_TRUE(io::write_3mf(model_of(box()), p).ok());
  const std::string types = zip_entry(p, "[Content_Types].xml");
  const std::string rels = zip_entry(p, "_rels/.rels");
  const std::string xml = zip_entry(p, "3D/3dmodel.model");
  EXPECT_NE(types.find("application/vnd.ms-package.3dmanufacturing-3dmodel+xml"), std::string::npos);
  EXPECT_NE(rels.find("Target=\"/3D/3dmodel.model\""), std::string::npos);
  ASSERT_FALSE(xml.empty());
  EXPECT_NE(xml.find("unit=\"millimeter\""), std::string::npos);
  const auto objects = parse_3mf_objects(xml);
  ASSERT_EQ(objects.size(), 1u);
  const Mesh& m = objects[0].mesh;
  EXPECT_EQ(objects[0].name, "cube");
  EXPECT_EQ(m.num_vertices(), 8);
  ASSERT_EQ(m.num_faces(), 12);
  ASSERT_GE(m.F.minCoeff(), 0);
  ASSERT_LT(m.F.maxCoeff(), 8);
  expect_closed(m);
  EXPECT_NEAR(signed_volume(m.V, m.F), 1.0, 1e-6);
  const std::regex item_re(R"(<item\b[^>]*objectid="1\")");
  EXPECT_TRUE(std::regex_search(xml, item_re));
}

TEST(StaticExport, ThreeMfObjectsEachGetAnObjectAndABuildItem) {
  const fs::path p = scratch("pieces.3mf");
  std::vector<Mesh> pieces = {box(), box(2, 1, 1, Eigen::Vector3d(3, 0, 0)), box(1, 1, 3, Eigen::Vector3d(0, 3, 0))};
  ASSERT_TRUE(io::write_3mf_objects(pieces, {"head", "body & <tail>", ""}, p).ok());
  const std::string xml = zip_entry(p, "3D/3dmodel.model");
  const auto objects = parse_3mf_objects(xml);
  ASSERT_EQ(objects.size(), 3u);
  EXPECT_EQ(objects[0].name, "head");
  EXPECT_EQ(objects[1].name, "body &amp; &lt;tail&gt;");
  EXPECT_EQ(objects[2].name, "object 3");
  const double volumes[] = {1, 2, 3};
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(objects[i].mesh.num_faces(), 12);
    expect_closed(objects[i].mesh);
    EXPECT_NEAR(signed_volume(objects[i].mesh.V, objects[i].mesh.F), volumes[i], 1e-6);
  }
  const std::regex item_re(R"(<item\b)");
  EXPECT_EQ(std::distance(std::sregex_iterator(xml.begin(), xml.end(), item_re), std::sregex_iterator()), 3);
}

TEST(StaticExport, ThreeMfWeldsSplitVerticesAndDropsDegenerateTriangles) {
  // The cube with every face on its own three vertices plus one zero-area sliver.
  Mesh m = box();
  Mesh split;
  split.V.resize(3 * 12 + 3, 3);
  split.F.resize(13, 3);
  for (int f = 0; f < 12; ++f)
    for (int c = 0; c < 3; ++c) {
      split.V.row(3 * f + c) = m.V.row(m.F(f, c));
      split.F(f, c) = 3 * f + c;
    }
  split.V.bottomRows(3) = m.V.topRows(1).replicate(3, 1);
  split.F.row(12) << 36, 37, 38;
  const fs::path p = scratch("split.3mf");
  ASSERT_TRUE(io::write_3mf_objects({split}, {}, p).ok());
  const auto objects = parse_3mf_objects(zip_entry(p, "3D/3dmodel.model"));
  ASSERT_EQ(objects.size(), 1u);
  EXPECT_EQ(objects[0].mesh.num_vertices(), 8);
  EXPECT_EQ(objects[0].mesh.num_faces(), 12);
  expect_closed(objects[0].mesh);
}

TEST(StaticExport, MillimetreHeightRestsOnZeroWithZUp) {
  // 1 x 2 x 0.5 model units, +Y up: 120 mm tall means 60 x 120 x 30 mm, height along +Z.
  for (const char* ext : {"stl", "3mf"}) {
    SCOPED_TRACE(ext);
    RiggedModel model = model_of(box(1, 2, 0.5, Eigen::Vector3d(5, -1, 2)));
    const fs::path p = scratch(std::string("tall.") + ext);
    io::SaveOptions so;
    so.units = io::Units::Millimetres;
    so.height_mm = 120;
    ASSERT_TRUE(io::save_model(model, p, so).ok());
    Mesh m;
    if (std::string(ext) == "stl") {
      m = read_binary_stl(p).mesh;
      weld_vertices(m, 0.0);
    } else {
      auto objects = parse_3mf_objects(zip_entry(p, "3D/3dmodel.model"));
      ASSERT_EQ(objects.size(), 1u);
      m = objects[0].mesh;
    }
    const Box b = bounding_box(m.V);
    EXPECT_NEAR(b.min.z(), 0.0, 1e-4);
    EXPECT_NEAR(b.size().z(), 120.0, 1e-4);
    EXPECT_NEAR(b.size().x(), 60.0, 1e-4);
    EXPECT_NEAR(b.size().y(), 30.0, 1e-4);
    expect_closed(m);
    // Rotating +Y to +Z keeps orientation: the volume stays positive.
    EXPECT_NEAR(signed_volume(m.V, m.F), 60.0 * 120.0 * 30.0, 1e-1);
  }
}

TEST(StaticExport, ObjRoundTripKeepsCornersUvsAndNormals) {
  RiggedModel model = model_of(box(1, 2, 3));
  Mesh& m = model.mesh;
  m.TC.resize(4, 2);
  m.TC << 0, 0, 1, 0, 1, 1, 0.25, 0.75;
  m.FTC.resize(12, 3);
  for (int f = 0; f < 12; ++f) m.FTC.row(f) << f % 4, (f + 1) % 4, (f + 2) % 4;
  m.N = face_normals(m.V, m.F);
  m.FN.resize(12, 3);
  for (int f = 0; f < 12; ++f) m.FN.row(f) << f, f, f;
  const fs::path p = scratch("box.obj");
  ASSERT_TRUE(io::write_obj(model, p).ok());

  // Every statement parsed by hand: v, vt, vn and f v/vt/vn with 1-based indices.
  std::ifstream in(p);
  std::string line;
  std::vector<Eigen::Vector3d> v, vn;
  std::vector<Eigen::Vector2d> vt;
  std::vector<std::array<int, 9>> f;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::string tag;
    s >> tag;
    if (tag == "v") {
      Eigen::Vector3d x;
      s >> x[0] >> x[1] >> x[2];
      v.push_back(x);
    } else if (tag == "vt") {
      Eigen::Vector2d x;
      s >> x[0] >> x[1];
      vt.push_back(x);
    } else if (tag == "vn") {
      Eigen::Vector3d x;
      s >> x[0] >> x[1] >> x[2];
      vn.push_back(x);
    } else if (tag == "f") {
      std::array<int, 9> c{};
      char slash;
      for (int k = 0; k < 3; ++k) s >> c[3 * k] >> slash >> c[3 * k + 1] >> slash >> c[3 * k + 2];
      f.push_back(c);
    }
  }
  ASSERT_EQ(v.size(), 8u);
  ASSERT_EQ(vt.size(), 4u);
  ASSERT_EQ(vn.size(), 12u);
  ASSERT_EQ(f.size(), 12u);
  for (int i = 0; i < 8; ++i) EXPECT_TRUE(v[i].isApprox(m.V.row(i).transpose(), 1e-12));
  // OBJ's v axis points up, ours (glTF's) down.
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(vt[i][1], 1.0 - m.TC(i, 1), 1e-12);
  for (int i = 0; i < 12; ++i)
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(f[i][3 * c] - 1, m.F(i, c));
      EXPECT_EQ(f[i][3 * c + 1] - 1, m.FTC(i, c));
      EXPECT_EQ(f[i][3 * c + 2] - 1, m.FN(i, c));
    }

  // And assimp's OBJ reader, through load_model, sees the same closed box and UVs.
  auto back = io::load_model(p);
  ASSERT_TRUE(back.ok()) << back.error().what();
  EXPECT_EQ(back->mesh.num_vertices(), 8);
  EXPECT_EQ(back->mesh.num_faces(), 12);
  expect_closed(back->mesh);
  EXPECT_NEAR(signed_volume(back->mesh.V, back->mesh.F), 6.0, 1e-9);
  ASSERT_TRUE(back->mesh.has_uv());
  for (int i = 0; i < 12; ++i)
    for (int c = 0; c < 3; ++c)
      EXPECT_TRUE(back->mesh.TC.row(back->mesh.FTC(i, c)).isApprox(m.TC.row(m.FTC(i, c)), 1e-6));
}

TEST(StaticExport, ObjWritesMaterialsBesideIt) {
  RiggedModel model = model_of(box());
  Material red;
  red.name = "red paint";
  red.base_color = Eigen::Vector4d(1, 0, 0, 1);
  Material blue;
  blue.name = "blue";
  blue.base_color = Eigen::Vector4d(0, 0, 1, 0.5);
  model.materials = {red, blue};
  model.mesh.FM = Eigen::VectorXi::Zero(12);
  model.mesh.FM.tail(6).setOnes();
  const fs::path p = scratch("painted.obj");
  ASSERT_TRUE(io::write_obj(model, p).ok());
  EXPECT_TRUE(fs::exists(p.parent_path() / "painted.mtl"));
  auto back = io::load_model(p);
  ASSERT_TRUE(back.ok()) << back.error().what();
  ASSERT_EQ(back->mesh.FM.size(), 12);
  // Faces keep their material's colour (assimp may add or reorder materials).
  int red_faces = 0, blue_faces = 0;
  for (int f = 0; f < 12; ++f) {
    const Eigen::Vector4d c = back->materials[back->mesh.FM[f]].base_color;
    red_faces += c.head<3>().isApprox(Eigen::Vector3d(1, 0, 0));
    blue_faces += c.head<3>().isApprox(Eigen::Vector3d(0, 0, 1)) && std::abs(c[3] - 0.5) < 1e-6;
  }
  EXPECT_EQ(red_faces, 6);
  EXPECT_EQ(blue_faces, 6);
}

TEST(StaticExport, BadInputLeavesNoFile) {
  Mesh nan = box();
  nan.V(3, 1) = std::nan("");
  for (const char* ext : {"stl", "3mf", "obj"}) {
    SCOPED_TRACE(ext);
    const fs::path p = scratch(std::string("bad.") + ext);
    Status s = io::save_model(model_of(nan), p);
    EXPECT_FALSE(s.ok());
    EXPECT_FALSE(fs::exists(p));
    Mesh empty;
    EXPECT_FALSE(io::save_model(model_of(empty), p).ok());
    EXPECT_FALSE(fs::exists(p));
  }
  // Missing directory: an error, not a crash.
  EXPECT_FALSE(io::write_3mf(model_of(box()), scratch("no/such/dir/x.3mf")).ok());
  EXPECT_FALSE(io::write_3mf_objects({}, {}, scratch("none.3mf")).ok());
  EXPECT_FALSE(io::write_3mf_objects({box()}, {"a", "b"}, scratch("names.3mf")).ok());
  EXPECT_FALSE(fs::exists(scratch("none.3mf")));
  // No temporary files left behind either.
  for (const auto& e : fs::directory_iterator(scratch("").parent_path()))
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
}
