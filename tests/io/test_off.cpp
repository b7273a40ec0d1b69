// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "../shared/data_path.hpp"
#include "chimera/core/geometry.hpp"
#include "chimera/core/topology.hpp"
#include "chimera/io/formats.hpp"
#include "chimera/io/load.hpp"

using namespace chimera;
namespace fs = std::filesystem;

namespace {

using chimera_test::data;

// Writes text to a fresh file in the test's temporary folder.
fs::path write_temp(const std::string& name, const std::string& text) {
  const fs::path dir = fs::path(testing::TempDir()) / "chimera_off";
  fs::create_directories(dir);
  const fs::path p = dir / name;
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

// A unit cube as six quads, outward (counter-clockwise seen from outside).
const char* kCubeQuads =
    "8 6 12\n"
    "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n"
    "4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 1 2 6 5\n4 2 3 7 6\n4 3 0 4 7\n";

std::string error_of(const std::string& name, const std::string& text) {
  auto r = io::read_off(write_temp(name, text));
  EXPECT_FALSE(r.ok()) << name << " was accepted";
  if (r.ok()) return "";
  EXPECT_EQ(r.error().kind, ErrorKind::BadInput) << r.error().what();
  EXPECT_EQ(r.error().what().find('\n'), std::string::npos);
  return r.error().message;
}

}  // namespace

TEST(Off, DinoIsClosedColouredCoff) {
  auto raw = io::read_off(data("dino/dino.off"));
  ASSERT_TRUE(raw.ok()) << raw.error().what();
  EXPECT_EQ(raw->mesh.num_faces(), 7828);
  EXPECT_EQ(raw->mesh.num_vertices(), 3916);
  ASSERT_EQ(raw->mesh.C.rows(), 3916);
  EXPECT_GE(raw->mesh.C.minCoeff(), 0.0);
  EXPECT_LE(raw->mesh.C.maxCoeff(), 1.0);
  // The file's colours are the integers 192 192 192 255.
  EXPECT_NEAR(raw->mesh.C(0, 0), 192.0 / 255.0, 1e-12);
  EXPECT_NEAR(raw->mesh.C(0, 3), 1.0, 1e-12);

  auto m = io::load_model(data("dino/dino.off"));
  ASSERT_TRUE(m.ok()) << m.error().what();
  EXPECT_EQ(m->mesh.C.rows(), m->mesh.num_vertices());
  auto t = analyze_topology(m->mesh.F, m->mesh.num_vertices());
  EXPECT_TRUE(t.closed());
  EXPECT_TRUE(t.oriented());
  EXPECT_EQ(t.components, 1);
}

TEST(Off, ElephantHasGenusThree) {
  auto m = io::load_model(data("elephant/elephant.off"));
  ASSERT_TRUE(m.ok()) << m.error().what();
  EXPECT_EQ(m->mesh.num_faces(), 5558);
  auto t = analyze_topology(m->mesh.F, m->mesh.num_vertices());
  EXPECT_TRUE(t.closed());
  EXPECT_TRUE(t.manifold());
  EXPECT_EQ(t.genus, 3);
}

TEST(Off, ManIsClosedWithOneComponent) {
  auto m = io::load_model(data("man/man.off"));
  ASSERT_TRUE(m.ok()) << m.error().what();
  EXPECT_EQ(m->mesh.num_faces(), 34986);
  auto t = analyze_topology(m->mesh.F, m->mesh.num_vertices());
  EXPECT_TRUE(t.closed());
  EXPECT_EQ(t.components, 1);
}

TEST(Off, BundledShapesAreClosedAndOutward) {
  for (const char* f : {"man/man.off", "armadillo/armadillo.off", "camel/camel.off", "elephant/elephant.off",
                        "dino/dino.off"}) {
    auto m = io::load_model(data(f));
    ASSERT_TRUE(m.ok()) << m.error().what();
    auto t = analyze_topology(m->mesh.F, m->mesh.num_vertices());
    EXPECT_TRUE(t.closed()) << f;
    EXPECT_TRUE(t.oriented()) << f;
    EXPECT_EQ(t.components, 1) << f;
    EXPECT_GT(signed_volume(m->mesh.V, m->mesh.F), 0.0) << f;
    EXPECT_FALSE(m->rigged());
  }
}

TEST(Off, QuadsAreFanTriangulated) {
  // Counts on the keyword line, comments and blank lines anywhere.
  auto r = io::read_off(write_temp("cube.off", std::string("# a cube\nOFF # keyword\n\n") + kCubeQuads + "\n# end\n"));
  ASSERT_TRUE(r.ok()) << r.error().what();
  EXPECT_EQ(r->mesh.num_faces(), 12);
  auto t = analyze_topology(r->mesh.F, r->mesh.num_vertices());
  EXPECT_TRUE(t.closed());
  EXPECT_EQ(t.genus, 0);
  EXPECT_NEAR(signed_volume(r->mesh.V, r->mesh.F), 1.0, 1e-12);
  EXPECT_EQ(r->mesh.C.rows(), 0);

  auto same_line = io::read_off(write_temp("cube2.off", std::string("OFF ") + kCubeQuads));
  ASSERT_TRUE(same_line.ok()) << same_line.error().what();
  EXPECT_EQ(same_line->mesh.num_faces(), 12);
}

TEST(Off, PentagonGivesThreeTriangles) {
  auto r = io::read_off(write_temp("penta.off",
                                   "OFF\n5 1 0\n1 0 0\n0.309 0.951 0\n-0.809 0.588 0\n-0.809 -0.588 0\n0.309 -0.951 0\n"
                                   "5 0 1 2 3 4 255 0 0\n"));  // trailing face colour ignored
  ASSERT_TRUE(r.ok()) << r.error().what();
  ASSERT_EQ(r->mesh.num_faces(), 3);
  for (int f = 0; f < 3; ++f) EXPECT_EQ(r->mesh.F(f, 0), 0);
  EXPECT_GT(face_normals(r->mesh.V, r->mesh.F).col(2).minCoeff(), 0.99);  // all counter-clockwise
}

TEST(Off, FloatColoursWithoutAlpha) {
  auto r = io::read_off(write_temp("c.off", "COFF\n3 1 0\n0 0 0 1.0 0.5 0.0\n1 0 0 0 0 1.0\n0 1 0 0.25 0.25 0.25\n3 0 1 2\n"));
  ASSERT_TRUE(r.ok()) << r.error().what();
  ASSERT_EQ(r->mesh.C.rows(), 3);
  EXPECT_TRUE(r->mesh.C.row(0).isApprox(Eigen::RowVector4d(1.0, 0.5, 0.0, 1.0)));
  EXPECT_TRUE(r->mesh.C.row(2).isApprox(Eigen::RowVector4d(0.25, 0.25, 0.25, 1.0)));
}

TEST(Off, IntegerColoursWithoutAlphaAreOpaque) {
  auto r = io::read_off(write_temp("ci.off", "COFF\n3 1 0\n0 0 0 255 0 0\n1 0 0 0 255 0\n0 1 0 0 0 51\n3 0 1 2\n"));
  ASSERT_TRUE(r.ok()) << r.error().what();
  EXPECT_TRUE(r->mesh.C.row(2).isApprox(Eigen::RowVector4d(0, 0, 0.2, 1.0)));
}

TEST(Off, NormalsAndColours) {
  auto r = io::read_off(write_temp("cn.off",
                                   "CNOFF\n3 1 0\n0 0 0 0 0 2 10 20 30 255\n1 0 0 0 0 1 0 0 0 255\n0 1 0 0 0 1 0 0 0 0\n3 0 1 2\n"));
  ASSERT_TRUE(r.ok()) << r.error().what();
  ASSERT_EQ(r->mesh.N.rows(), 3);
  EXPECT_TRUE(r->mesh.N.row(0).isApprox(Eigen::RowVector3d(0, 0, 1)));  // normalized
  EXPECT_EQ(r->mesh.FN, r->mesh.F);
  EXPECT_NEAR(r->mesh.C(0, 1), 20.0 / 255.0, 1e-12);
  EXPECT_NEAR(r->mesh.C(2, 3), 0.0, 1e-12);

  auto n = io::read_off(write_temp("n.off", "NOFF\n3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n"));
  ASSERT_TRUE(n.ok()) << n.error().what();
  EXPECT_EQ(n->mesh.N.rows(), 3);
  EXPECT_EQ(n->mesh.C.rows(), 0);
}

TEST(Off, BadInputIsRejectedWithOneLine) {
  const std::string tri = "0 0 0\n1 0 0\n0 1 0\n";
  EXPECT_NE(error_of("binary.off", "OFF BINARY\n\x01\x02\x03").find("binary OFF is unsupported"), std::string::npos);
  EXPECT_NE(error_of("nocounts.off", "OFF\n").find("counts"), std::string::npos);
  EXPECT_NE(error_of("onecount.off", "OFF\n3\n" + tri + "3 0 1 2\n").find("#vertices #faces"), std::string::npos);
  EXPECT_NE(error_of("badcount.off", "OFF\n3 x 0\n" + tri + "3 0 1 2\n").find("not an integer"), std::string::npos);
  EXPECT_NE(error_of("negcount.off", "OFF\n-3 1 0\n" + tri + "3 0 1 2\n").find("negative"), std::string::npos);
  EXPECT_NE(error_of("truncv.off", "OFF\n5 1 0\n" + tri).find("truncated"), std::string::npos);
  EXPECT_NE(error_of("truncf.off", "OFF\n3 2 0\n" + tri + "3 0 1 2\n").find("truncated"), std::string::npos);
  EXPECT_NE(error_of("hugef.off", "OFF\n3 999999999999 0\n" + tri + "3 0 1 2\n").find("truncated"), std::string::npos);
  EXPECT_NE(error_of("range.off", "OFF\n3 1 0\n" + tri + "3 0 1 3\n").find("uses vertex index 3, out of range (the file has 3 vertices)"), std::string::npos);
  EXPECT_NE(error_of("negidx.off", "OFF\n3 1 0\n" + tri + "3 0 -1 2\n").find("uses vertex index -1, out of range"), std::string::npos);
  EXPECT_NE(error_of("nan.off", "OFF\n3 1 0\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n").find("NaN"), std::string::npos);
  EXPECT_NE(error_of("inf.off", "OFF\n3 1 0\n0 0 0\n1 -inf 0\n0 1 0\n3 0 1 2\n").find("Inf"), std::string::npos);
  EXPECT_NE(error_of("word.off", "OFF\n3 1 0\n0 0 0\n1 zero 0\n0 1 0\n3 0 1 2\n").find("not a number"), std::string::npos);
  EXPECT_NE(error_of("short.off", "OFF\n3 1 0\n0 0 0\n1 0\n0 1 0\n3 0 1 2\n").find("expected 3"), std::string::npos);
  EXPECT_NE(error_of("edge.off", "OFF\n3 1 0\n" + tri + "2 0 1\n").find("corners"), std::string::npos);
  EXPECT_NE(error_of("fewidx.off", "OFF\n3 1 0\n" + tri + "4 0 1 2\n").find("corners"), std::string::npos);
  EXPECT_NE(error_of("fracidx.off", "OFF\n3 1 0\n" + tri + "3 0 1.5 2\n").find("not an integer"), std::string::npos);
  EXPECT_NE(error_of("nofaces.off", "OFF\n3 0 0\n" + tri).find("no faces"), std::string::npos);
  EXPECT_NE(error_of("colours.off", "COFF\n3 1 0\n0 0 0 1 2\n1 0 0 1 2\n0 1 0 1 2\n3 0 1 2\n").find("colour"),
            std::string::npos);
  EXPECT_NE(error_of("colrange.off", "COFF\n3 1 0\n0 0 0 300 0 0\n1 0 0 0 0 0\n0 1 0 0 0 0\n3 0 1 2\n").find("outside"),
            std::string::npos);
  EXPECT_NE(error_of("4d.off", "4OFF\n3 1 0\n0 0 0 1\n1 0 0 1\n0 1 0 1\n3 0 1 2\n").find("unsupported"), std::string::npos);
  EXPECT_NE(error_of("empty.off", "# nothing\n\n").find("empty"), std::string::npos);
}

TEST(Off, CorpusFilesAreRejected) {
  const fs::path bad = fs::path(CHIMERA_TEST_DIR) / "data/bad";
  for (const char* f : {"nan.off", "inf.off", "index_out_of_range.off", "no_faces.off"}) {
    if (!fs::exists(bad / f)) continue;  // the corpus belongs to the CLI tests
    auto r = io::load_model(bad / f);
    EXPECT_FALSE(r.ok()) << f;
    if (!r.ok()) EXPECT_EQ(r.error().kind, ErrorKind::BadInput) << r.error().what();
  }
  if (fs::exists(bad / "accepted/tetrahedron.off")) {
    auto r = io::load_model(bad / "accepted/tetrahedron.off");
    ASSERT_TRUE(r.ok()) << r.error().what();
    EXPECT_TRUE(analyze_topology(r->mesh.F, r->mesh.num_vertices()).closed());
  }
}
