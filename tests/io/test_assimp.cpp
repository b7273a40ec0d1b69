// SPDX-License-Identifier: GPL-3.0-or-later
// The assimp reader on hand-written OBJ, PLY, STL and .x files, on files that are not models, and on
// a rigged, animated cylinder that assimp's own COLLADA and FBX exporters write.
#include <gtest/gtest.h>

#include <assimp/Exporter.hpp>
#include <assimp/scene.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <unistd.h>
#include <set>

#include "../shared/external_tool.hpp"
#include "chimera/core/geometry.hpp"
#include "chimera/core/skinning.hpp"
#include "chimera/core/topology.hpp"
#include "chimera/io/formats.hpp"
#include "chimera/io/load.hpp"

using namespace chimera;
namespace fs = std::filesystem;

namespace {

// One directory per process, removed when the tests end.
struct ScratchDir {
  fs::path path = fs::temp_directory_path() / ("chimera_assimp_" + std::to_string(::getpid()));
  ScratchDir() { fs::create_directories(path); }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

fs::path scratch_dir() {
  static ScratchDir dir;
  return dir.path;
}

fs::path write_text(const std::string& name, const std::string& text) {
  const fs::path p = scratch_dir() / name;
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

void expect_closed(const Mesh& m) {
  const auto r = analyze_topology(m.F, m.num_vertices());
  EXPECT_TRUE(r.closed());
  EXPECT_TRUE(r.manifold());
  EXPECT_TRUE(r.oriented());
  EXPECT_EQ(r.components, 1);
}

void expect_bad_input(const fs::path& p, const std::string& fragment = "") {
  auto r = io::load_model(p);
  ASSERT_FALSE(r.ok()) << p << " was read as a model with " << r->mesh.num_faces() << " triangles";
  EXPECT_EQ(r.error().kind, ErrorKind::BadInput) << r.error().what();
  EXPECT_EQ(r.error().file, p.string());
  EXPECT_FALSE(r.error().message.empty());
  EXPECT_EQ(r.error().message.find('\n'), std::string::npos) << r.error().message;
  if (!fragment.empty()) {
    EXPECT_NE(r.error().message.find(fragment), std::string::npos) << r.error().message;
  }
}

const char* kCubeObj = R"(# unit cube, quads, two materials
mtllib cube.mtl
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 0 0 1
v 1 0 1
v 1 1 1
v 0 1 1
vt 0 0
vt 1 0
vt 1 1
vt 0 1
usemtl red
f 1/1 4/4 3/3 2/2
f 5/1 6/2 7/3 8/4
f 1/1 2/2 6/3 5/4
usemtl green
f 2/1 3/2 7/3 6/4
f 3/1 4/2 8/3 7/4
f 4/1 1/2 5/3 8/4
)";

const char* kCubeMtl = R"(newmtl red
Kd 1 0 0
newmtl green
Kd 0 1 0
d 0.5
)";

}  // namespace

TEST(Assimp, ObjQuadsAreTriangulatedWeldedAndCarryMaterials) {
  write_text("cube.mtl", kCubeMtl);
  auto r = io::load_model(write_text("cube.obj", kCubeObj));
  ASSERT_TRUE(r.ok()) << r.error().what();
  const Mesh& m = r->mesh;
  EXPECT_EQ(m.num_faces(), 12);
  EXPECT_EQ(m.num_vertices(), 8);
  expect_closed(m);
  EXPECT_NEAR(signed_volume(m.V, m.F), 1.0, 1e-9);
  EXPECT_FALSE(r->rigged());
  ASSERT_TRUE(m.has_uv());
  ASSERT_EQ(m.FM.size(), 12);
  int red = 0, green = 0;
  for (int f = 0; f < 12; ++f) {
    const Eigen::Vector4d c = r->materials.at(m.FM[f]).base_color;
    red += c.isApprox(Eigen::Vector4d(1, 0, 0, 1));
    green += c.isApprox(Eigen::Vector4d(0, 1, 0, 0.5));
  }
  EXPECT_EQ(red, 6);
  EXPECT_EQ(green, 6);
}

TEST(Assimp, ObjUvsFollowTheGltfConvention) {
  auto r = io::read_with_assimp(write_text("tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0.25 0.125\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n"));
  ASSERT_TRUE(r.ok()) << r.error().what();
  ASSERT_TRUE(r->mesh.has_uv());
  const auto& m = r->mesh;
  // The corner at (0,0,0) has OBJ uv (0.25, 0.125): v flips to 0.875.
  for (int c = 0; c < 3; ++c)
    if (m.V.row(m.F(0, c)).isZero()) {
      EXPECT_TRUE(m.TC.row(m.FTC(0, c)).isApprox(Eigen::RowVector2d(0.25, 0.875)));
    }
}

TEST(Assimp, ObjTextureBesideTheModelBecomesAnImage) {
  const std::string png = std::string("\x89PNG\r\n\x1a\n", 8) + "not really pixels";
  write_text("skin.png", png);
  write_text("textured.mtl", "newmtl skin\nKd 1 1 1\nmap_Kd skin.png\n");
  auto r = io::load_model(write_text("textured.obj", "mtllib textured.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n"
                                                      "usemtl skin\nf 1/1 2/2 3/3\n"));
  ASSERT_TRUE(r.ok()) << r.error().what();
  ASSERT_EQ(r->mesh.FM.size(), 1);
  const Material& mat = r->materials.at(r->mesh.FM[0]);
  ASSERT_GE(mat.base_color_image, 0);
  const Image& img = r->images.at(mat.base_color_image);
  EXPECT_EQ(img.mime_type, "image/png");
  EXPECT_EQ(std::string(img.bytes.begin(), img.bytes.end()), png);
}

TEST(Assimp, AsciiPlyKeepsVertexColours) {
  const std::string ply = R"(ply
format ascii 1.0
element vertex 4
property float x
property float y
property float z
property uchar red
property uchar green
property uchar blue
element face 4
property list uchar int vertex_indices
end_header
0 0 0 255 0 0
1 0 0 255 0 0
0 1 0 0 0 255
0 0 1 0 0 255
3 0 2 1
3 0 1 3
3 0 3 2
3 1 2 3
)";
  auto r = io::load_model(write_text("tetra.ply", ply));
  ASSERT_TRUE(r.ok()) << r.error().what();
  const Mesh& m = r->mesh;
  EXPECT_EQ(m.num_faces(), 4);
  EXPECT_EQ(m.num_vertices(), 4);
  expect_closed(m);
  EXPECT_NEAR(signed_volume(m.V, m.F), 1.0 / 6.0, 1e-9);
  ASSERT_EQ(m.C.rows(), 4);
  for (int v = 0; v < 4; ++v) {
    const bool low = m.V(v, 2) == 0 && m.V(v, 1) == 0;
    const Eigen::Vector3d expect = low ? Eigen::Vector3d(1, 0, 0) : Eigen::Vector3d(0, 0, 1);
    EXPECT_TRUE(m.C.row(v).head<3>().transpose().isApprox(expect, 1e-6)) << m.C.row(v);
  }
}

TEST(Assimp, AsciiStlIsWeldedClosed) {
  const std::string stl = R"(solid tetra
facet normal 0 0 -1
 outer loop
  vertex 0 0 0
  vertex 0 1 0
  vertex 1 0 0
 endloop
endfacet
facet normal 0 -1 0
 outer loop
  vertex 0 0 0
  vertex 1 0 0
  vertex 0 0 1
 endloop
endfacet
facet normal -1 0 0
 outer loop
  vertex 0 0 0
  vertex 0 0 1
  vertex 0 1 0
 endloop
endfacet
facet normal 1 1 1
 outer loop
  vertex 1 0 0
  vertex 0 1 0
  vertex 0 0 1
 endloop
endfacet
endsolid tetra
)";
  auto r = io::load_model(write_text("tetra.stl", stl));
  ASSERT_TRUE(r.ok()) << r.error().what();
  EXPECT_EQ(r->mesh.num_faces(), 4);
  EXPECT_EQ(r->mesh.num_vertices(), 4);
  expect_closed(r->mesh);
  EXPECT_NEAR(signed_volume(r->mesh.V, r->mesh.F), 1.0 / 6.0, 1e-9);
}

TEST(Assimp, DirectXTextFrameTransformIsBaked) {
  const std::string x = R"(xof 0303txt 0032
Frame Root {
  FrameTransformMatrix {
    1.0,0.0,0.0,0.0,
    0.0,1.0,0.0,0.0,
    0.0,0.0,1.0,0.0,
    2.0,0.0,0.0,1.0;;
  }
  Mesh Tetra {
    4;
    0.0;0.0;0.0;,
    1.0;0.0;0.0;,
    0.0;1.0;0.0;,
    0.0;0.0;1.0;;
    4;
    3;0,2,1;,
    3;0,1,3;,
    3;0,3,2;,
    3;1,2,3;;
  }
}
)";
  auto r = io::load_model(write_text("tetra.x", x));
  ASSERT_TRUE(r.ok()) << r.error().what();
  const Mesh& m = r->mesh;
  EXPECT_EQ(m.num_faces(), 4);
  EXPECT_EQ(m.num_vertices(), 4);
  expect_closed(m);
  // The frame's translation (row-vector convention in .x) moves the tetrahedron to x in [2, 3].
  const Box b = bounding_box(m.V);
  EXPECT_NEAR(b.min.x(), 2.0, 1e-9);
  EXPECT_NEAR(b.max.x(), 3.0, 1e-9);
  EXPECT_NEAR(std::abs(signed_volume(m.V, m.F)), 1.0 / 6.0, 1e-9);
  // .x is left-handed with clockwise front faces: converted, the solid still faces outward.
  EXPECT_GT(signed_volume(m.V, m.F), 0.0);
}

TEST(Assimp, TextThatIsNotAModelIsAClearError) {
  const std::string prose =
      "Dear reader,\nthis is a plain text file that merely carries a model's file extension.\n"
      "It has several lines, none of them a model statement, and is long enough to look like a header.\n";
  for (const char* ext : {"obj", "stl", "ply", "x", "fbx", "dae", "3ds"}) {
    SCOPED_TRACE(ext);
    expect_bad_input(write_text(std::string("letter.") + ext, prose));
  }
  expect_bad_input(write_text("letter2.obj", "hello world\n"), "not an OBJ model");
  // "solid" starts an ASCII STL, but nothing follows.
  expect_bad_input(write_text("snake.stl", "solid snake is a character in a game, not a mesh\n"));
}

TEST(Assimp, EmptyScenesAndNanCoordinatesAreRejected) {
  expect_bad_input(write_text("empty.obj", "# nothing here\n# at all\n"));
  expect_bad_input(write_text("points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\np 1 2 3\n"));
  expect_bad_input(write_text("nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n"), "non-finite");
  expect_bad_input(write_text("nan.stl",
                              "solid n\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex nan 0 0\nvertex 0 1 0\n"
                              "endloop\nendfacet\nendsolid n\n"),
                   "non-finite");
  expect_bad_input(write_text("badindex.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n"));
  expect_bad_input(write_text("truncated.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"));
}

// ---------------------------------------------------------------------------------------------
// A rigged cylinder: 3 bones along +Y, smooth weights between bone centres, and one clip.

namespace {

constexpr double kHeight = 3.0, kRadius = 0.3;
constexpr int kRings = 13, kSegments = 12;
const Eigen::Vector3d kArmatureOffset(0.5, 0.0, 0.0);  // a non-joint node above the bones
const Eigen::Vector3d kMeshOffset(0.0, 0.0, 0.25);     // the mesh node's own transform

RiggedModel rigged_cylinder() {
  RiggedModel m;
  Mesh& mesh = m.mesh;
  const int nv = kRings * kSegments + 2;
  mesh.V.resize(nv, 3);
  for (int r = 0; r < kRings; ++r)
    for (int s = 0; s < kSegments; ++s) {
      const double a = 2 * M_PI * s / kSegments, y = kHeight * r / (kRings - 1);
      mesh.V.row(r * kSegments + s) << kRadius * std::cos(a), y, -kRadius * std::sin(a);
    }
  const int bottom = nv - 2, top = nv - 1;
  mesh.V.row(bottom) << 0, 0, 0;
  mesh.V.row(top) << 0, kHeight, 0;
  std::vector<Eigen::Vector3i> f;
  for (int r = 0; r + 1 < kRings; ++r)
    for (int s = 0; s < kSegments; ++s) {
      const int a = r * kSegments + s, b = r * kSegments + (s + 1) % kSegments;
      const int c = a + kSegments, d = b + kSegments;
      f.emplace_back(a, b, d);
      f.emplace_back(a, d, c);
    }
  for (int s = 0; s < kSegments; ++s) {
    f.emplace_back(bottom, (s + 1) % kSegments, s);
    f.emplace_back(top, (kRings - 1) * kSegments + s, (kRings - 1) * kSegments + (s + 1) % kSegments);
  }
  mesh.F.resize(static_cast<int>(f.size()), 3);
  for (size_t i = 0; i < f.size(); ++i) mesh.F.row(static_cast<int>(i)) = f[i].transpose();

  for (int j = 0; j < 3; ++j) {
    Joint joint;
    joint.name = "Bone" + std::to_string(j);
    joint.parent = j - 1;
    joint.rest.t = j == 0 ? Eigen::Vector3d(0, 0, 0) : Eigen::Vector3d(0, 1, 0);
    m.skeleton.joints.push_back(joint);
  }
  rebind_to_rest(m.skeleton);

  // Piecewise linear between bone centres y = 0.5, 1.5, 2.5.
  std::vector<std::vector<Influence>> inf(nv);
  for (int v = 0; v < nv; ++v) {
    const double y = std::clamp(mesh.V(v, 1) - 0.5, 0.0, 2.0);
    const int lo = std::min(static_cast<int>(std::floor(y)), 1);
    const double u = y - lo;
    inf[v].push_back({lo, 1 - u});
    inf[v].push_back({lo + 1, u});
  }
  m.weights = make_weights(nv, 3, inf);

  Clip clip;
  clip.name = "Bend";
  JointAnimation root;
  root.joint = 0;
  root.translation.times = {0.0, 1.0};
  root.translation.values = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0.5, 0)};
  JointAnimation mid;
  mid.joint = 1;
  mid.rotation.times = {0.0, 0.5, 1.0};
  mid.rotation.values = {Eigen::Quaterniond::Identity(),
                         Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 4, Eigen::Vector3d::UnitZ())),
                         Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()))};
  JointAnimation tip;
  tip.joint = 2;
  tip.scale.times = {0.0, 1.0};
  tip.scale.values = {Eigen::Vector3d::Ones(), Eigen::Vector3d(1.5, 1.5, 1.5)};
  clip.channels = {root, mid, tip};
  m.clips.push_back(clip);
  return m;
}

aiMatrix4x4 to_ai(const Eigen::Matrix4d& m) {
  return aiMatrix4x4(m(0, 0), m(0, 1), m(0, 2), m(0, 3), m(1, 0), m(1, 1), m(1, 2), m(1, 3), m(2, 0), m(2, 1),
                     m(2, 2), m(2, 3), m(3, 0), m(3, 1), m(3, 2), m(3, 3));
}

Eigen::Matrix4d translation(const Eigen::Vector3d& t) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topRightCorner<3, 1>() = t;
  return m;
}

aiNode* child(aiNode* parent, const std::string& name, const Eigen::Matrix4d& local) {
  auto* n = new aiNode(name);
  n->mTransformation = to_ai(local);
  aiNode* kids[] = {n};
  parent->addChildren(1, kids);
  return n;
}

// The same character as an assimp scene: Scene -> {Cylinder (mesh, offset), Armature (offset) ->
// Bone0 -> Bone1 -> Bone2}, its clip keyed in ticks of 1/tps seconds.
std::unique_ptr<aiScene> to_ai_scene(const RiggedModel& m, double tps) {
  auto s = std::make_unique<aiScene>();
  s->mRootNode = new aiNode("Scene");
  aiNode* mesh_node = child(s->mRootNode, "Cylinder", translation(kMeshOffset));
  mesh_node->mMeshes = new unsigned[1]{0};
  mesh_node->mNumMeshes = 1;
  aiNode* parent = child(s->mRootNode, "Armature", translation(kArmatureOffset));
  for (int j = 0; j < m.skeleton.size(); ++j) {
    Eigen::Matrix4d local = m.skeleton.joints[j].rest.matrix();
    if (j == 0) local = translation(-kArmatureOffset) * local;
    parent = child(parent, m.skeleton.joints[j].name, local);
  }

  s->mMaterials = new aiMaterial*[1];
  s->mNumMaterials = 1;
  s->mMaterials[0] = new aiMaterial();
  aiString mat_name("Skin");
  s->mMaterials[0]->AddProperty(&mat_name, AI_MATKEY_NAME);
  aiColor4D grey(0.8f, 0.7f, 0.6f, 1.0f);
  s->mMaterials[0]->AddProperty(&grey, 1, AI_MATKEY_COLOR_DIFFUSE);

  auto* mesh = new aiMesh();
  s->mMeshes = new aiMesh*[1]{mesh};
  s->mNumMeshes = 1;
  mesh->mName = "Cylinder";
  mesh->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
  mesh->mMaterialIndex = 0;
  mesh->mNumVertices = static_cast<unsigned>(m.mesh.num_vertices());
  mesh->mVertices = new aiVector3D[mesh->mNumVertices];
  mesh->mNormals = new aiVector3D[mesh->mNumVertices];
  const MatrixX3d N = vertex_normals(m.mesh.V, m.mesh.F);
  for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
    const Eigen::Vector3d p = m.mesh.V.row(v).transpose() - kMeshOffset;  // mesh space
    mesh->mVertices[v] = aiVector3D(p.x(), p.y(), p.z());
    mesh->mNormals[v] = aiVector3D(N(v, 0), N(v, 1), N(v, 2));
  }
  mesh->mNumFaces = static_cast<unsigned>(m.mesh.num_faces());
  mesh->mFaces = new aiFace[mesh->mNumFaces];
  for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
    mesh->mFaces[f].mNumIndices = 3;
    mesh->mFaces[f].mIndices = new unsigned[3];
    for (int c = 0; c < 3; ++c) mesh->mFaces[f].mIndices[c] = static_cast<unsigned>(m.mesh.F(f, c));
  }
  mesh->mNumBones = static_cast<unsigned>(m.skeleton.size());
  mesh->mBones = new aiBone*[mesh->mNumBones];
  for (int j = 0; j < m.skeleton.size(); ++j) {
    auto* b = new aiBone();
    b->mName = m.skeleton.joints[j].name;
    // Offset: mesh space -> bone space = inverse bind (model -> joint) * mesh node transform.
    b->mOffsetMatrix = to_ai(m.skeleton.joints[j].inverse_bind * translation(kMeshOffset));
    std::vector<aiVertexWeight> w;
    for (int v = 0; v < m.weights.rows(); ++v) {
      const double x = m.weights.coeff(v, j);
      if (x > 0) w.emplace_back(static_cast<unsigned>(v), static_cast<float>(x));
    }
    b->mNumWeights = static_cast<unsigned>(w.size());
    b->mWeights = new aiVertexWeight[w.size()];
    std::copy(w.begin(), w.end(), b->mWeights);
    mesh->mBones[j] = b;
  }

  const Clip& c = m.clips[0];
  auto* anim = new aiAnimation();
  s->mAnimations = new aiAnimation*[1]{anim};
  s->mNumAnimations = 1;
  anim->mName = c.name;
  anim->mTicksPerSecond = tps;
  anim->mDuration = c.duration() * tps;
  anim->mNumChannels = static_cast<unsigned>(c.channels.size());
  anim->mChannels = new aiNodeAnim*[anim->mNumChannels];
  for (size_t k = 0; k < c.channels.size(); ++k) {
    const JointAnimation& ch = c.channels[k];
    const Joint& joint = m.skeleton.joints[ch.joint];
    auto* na = new aiNodeAnim();
    na->mNodeName = joint.name;
    // All three tracks keyed at the same times: assimp's COLLADA exporter pairs them up key by
    // key. Sampling linear tracks at a superset of their key times reproduces them exactly.
    std::set<double> times(ch.translation.times.begin(), ch.translation.times.end());
    times.insert(ch.rotation.times.begin(), ch.rotation.times.end());
    times.insert(ch.scale.times.begin(), ch.scale.times.end());
    const unsigned n = static_cast<unsigned>(times.size());
    na->mNumPositionKeys = na->mNumRotationKeys = na->mNumScalingKeys = n;
    na->mPositionKeys = new aiVectorKey[n];
    na->mRotationKeys = new aiQuatKey[n];
    na->mScalingKeys = new aiVectorKey[n];
    unsigned i = 0;
    for (double t : times) {
      Eigen::Vector3d p = sample(ch.translation, t, joint.rest.t);
      if (ch.joint == 0) p -= kArmatureOffset;
      const Eigen::Quaterniond q = sample(ch.rotation, t, joint.rest.r);
      const Eigen::Vector3d sc = sample(ch.scale, t, joint.rest.s);
      na->mPositionKeys[i] = aiVectorKey(t * tps, aiVector3D(p.x(), p.y(), p.z()));
      na->mRotationKeys[i] = aiQuatKey(t * tps, aiQuaternion(q.w(), q.x(), q.y(), q.z()));
      na->mScalingKeys[i] = aiVectorKey(t * tps, aiVector3D(sc.x(), sc.y(), sc.z()));
      ++i;
    }
    anim->mChannels[k] = na;
  }
  return s;
}

bool has_exporter(const std::string& id) {
  Assimp::Exporter ex;
  for (size_t i = 0; i < ex.GetExportFormatCount(); ++i)
    if (id == ex.GetExportFormatDescription(i)->id) return true;
  return false;
}

// Nearest vertex of `V` to p (the read-back mesh is welded and may be reordered).
int nearest(const MatrixX3d& V, const Eigen::RowVector3d& p, double* dist) {
  int best = -1;
  double bd = INFINITY;
  for (int v = 0; v < V.rows(); ++v)
    if (const double d = (V.row(v) - p).squaredNorm(); d < bd) bd = d, best = v;
  *dist = std::sqrt(bd);
  return best;
}

void check_round_trip(const std::string& format, const std::string& ext, double tps) {
  // Debian's libassimp (scripts/bootstrap) has it: a missing exporter fails unless CHIMERA_ALLOW_SKIP=1.
  CHIMERA_REQUIRE_TOOL(has_exporter(format) ? std::string() : "assimp has no '" + format + "' exporter");
  const RiggedModel truth = rigged_cylinder();
  ASSERT_EQ(validate_model(truth), "");
  // Our own ground truth first: LBS at rest reproduces V.
  ASSERT_TRUE(pose_vertices(truth, rest_pose(truth.skeleton)).isApprox(truth.mesh.V, 1e-12));

  const fs::path p = scratch_dir() / ("cylinder." + ext);
  {
    auto scene = to_ai_scene(truth, tps);
    Assimp::Exporter ex;
    ASSERT_EQ(ex.Export(scene.get(), format, p.string()), aiReturn_SUCCESS) << ex.GetErrorString();
  }
  if (ext == "fbx") {
    // assimp 5.2's FBX exporter connects scale curves to "Lcl Scale"; FBX (and its own reader)
    // calls the property "Lcl Scaling". Fix the exporter's slip, not our reader.
    std::ifstream in(p, std::ios::binary);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    in.close();
    const std::string wrong = "\"Lcl Scale\"", right = "\"Lcl Scaling\"";
    for (size_t at = text.find(wrong); at != std::string::npos; at = text.find(wrong, at + right.size()))
      text.replace(at, wrong.size(), right);
    std::ofstream(p, std::ios::binary) << text;
  }
  auto r = io::load_model(p);
  ASSERT_TRUE(r.ok()) << r.error().what();
  const RiggedModel& m = r.value();
  ASSERT_TRUE(m.rigged());
  EXPECT_EQ(m.mesh.num_faces(), truth.mesh.num_faces());
  EXPECT_EQ(m.mesh.num_vertices(), truth.mesh.num_vertices());
  expect_closed(m.mesh);

  // Joints: each bone, parents before children, the chain intact.
  int jt[3];
  for (int j = 0; j < 3; ++j) {
    jt[j] = m.skeleton.find(truth.skeleton.joints[j].name);
    ASSERT_GE(jt[j], 0) << truth.skeleton.joints[j].name;
  }
  EXPECT_EQ(m.skeleton.joints[jt[1]].parent, jt[0]);
  EXPECT_EQ(m.skeleton.joints[jt[2]].parent, jt[1]);
  EXPECT_EQ(validate_skeleton(m.skeleton), "");

  // The file's scale unit (FBX: centimetres, assimp writes 1 cm) is metadata only; geometry keeps
  // its numbers.
  const double unit = 1.0;
  EXPECT_NEAR(m.meta.metres_per_unit, ext == "fbx" ? 0.01 : 1.0, 1e-9);
  std::vector<int> match(truth.mesh.num_vertices());
  for (int v = 0; v < truth.mesh.num_vertices(); ++v) {
    double d = 0;
    match[v] = nearest(m.mesh.V, unit * truth.mesh.V.row(v), &d);
    ASSERT_LT(d, 1e-5) << "vertex " << v;
  }
  // Weights per joint within 1e-5.
  for (int v = 0; v < truth.mesh.num_vertices(); ++v)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(m.weights.coeff(match[v], jt[j]), truth.weights.coeff(v, j), 1e-5);
  // LBS at the rest pose reproduces the mesh: inverse binds agree with the rest skeleton.
  const MatrixX3d rest = pose_vertices(m, rest_pose(m.skeleton));
  EXPECT_LT((rest - m.mesh.V).cwiseAbs().maxCoeff(), 1e-5);

  // The clip survives: its name, duration (ticks over ticks per second) and poses.
  const Clip* clip = m.find_clip("Bend");
  ASSERT_NE(clip, nullptr) << (m.clips.empty() ? "no clips" : "first clip: " + m.clips[0].name);
  EXPECT_NEAR(clip->duration(), 1.0, 1e-4);
  for (double t : {0.0, 0.25, 0.5, 0.8, 1.0}) {
    SCOPED_TRACE("t = " + std::to_string(t));
    const MatrixX3d want = pose_vertices(truth, sample_clip(truth.skeleton, truth.clips[0], t));
    const MatrixX3d got = pose_vertices(m, sample_clip(m.skeleton, *clip, t));
    double worst = 0;
    for (int v = 0; v < truth.mesh.num_vertices(); ++v)
      worst = std::max(worst, (got.row(match[v]) - unit * want.row(v)).norm());
    EXPECT_LT(worst, 1e-4);
  }
}

}  // namespace

// assimp 5.2's COLLADA and FBX exporters write key ticks as if they were seconds, so the scene is
// keyed in seconds (1 tick per second). Reading back still converts ticks: its COLLADA reader
// reports milliseconds (1000 ticks per second), its FBX reader frames.
TEST(Assimp, RiggedCylinderRoundTripsThroughCollada) { check_round_trip("collada", "dae", 1.0); }

// Its binary FBX exporter writes files its own FBX reader rejects ("block offset is out of
// range"); the ASCII flavour reads back.
TEST(Assimp, RiggedCylinderRoundTripsThroughFbx) { check_round_trip("fbxa", "fbx", 1.0); }

TEST(Assimp, EmbeddedFbxTextureBecomesAnImage) {
  CHIMERA_REQUIRE_TOOL(has_exporter("fbxa") ? std::string() : std::string("assimp has no 'fbxa' exporter"));
  const std::string png = std::string("\x89PNG\r\n\x1a\n", 8) + "embedded pixel bytes";
  const fs::path p = scratch_dir() / "embedded.fbx";
  {
    auto s = std::make_unique<aiScene>();
    s->mRootNode = new aiNode("Root");
    s->mRootNode->mMeshes = new unsigned[1]{0};
    s->mRootNode->mNumMeshes = 1;
    auto* m = new aiMesh();
    s->mMeshes = new aiMesh*[1]{m};
    s->mNumMeshes = 1;
    m->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
    m->mNumVertices = 3;
    m->mVertices = new aiVector3D[3]{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    m->mTextureCoords[0] = new aiVector3D[3]{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    m->mNumUVComponents[0] = 2;
    m->mNumFaces = 1;
    m->mFaces = new aiFace[1];
    m->mFaces[0].mNumIndices = 3;
    m->mFaces[0].mIndices = new unsigned[3]{0, 1, 2};
    s->mMaterials = new aiMaterial*[1]{new aiMaterial()};
    s->mNumMaterials = 1;
    aiString ref("*0");
    s->mMaterials[0]->AddProperty(&ref, AI_MATKEY_TEXTURE_DIFFUSE(0));
    auto* t = new aiTexture();
    s->mTextures = new aiTexture*[1]{t};
    s->mNumTextures = 1;
    t->mWidth = static_cast<unsigned>(png.size());  // compressed: mWidth bytes, mHeight 0
    t->mHeight = 0;
    std::strcpy(t->achFormatHint, "png");
    auto* bytes = new char[png.size()];
    std::memcpy(bytes, png.data(), png.size());
    t->pcData = reinterpret_cast<aiTexel*>(bytes);
    t->mFilename = "embedded_skin.png";
    Assimp::Exporter ex;
    ASSERT_EQ(ex.Export(s.get(), "fbxa", p.string()), aiReturn_SUCCESS) << ex.GetErrorString();
  }
  ASSERT_FALSE(fs::exists(scratch_dir() / "embedded_skin.png"));  // the image can only come from the file
  auto r = io::load_model(p);
  ASSERT_TRUE(r.ok()) << r.error().what();
  ASSERT_EQ(r->images.size(), 1u);
  EXPECT_EQ(r->images[0].mime_type, "image/png");
  EXPECT_EQ(std::string(r->images[0].bytes.begin(), r->images[0].bytes.end()), png);
  ASSERT_EQ(r->mesh.FM.size(), 1);
  EXPECT_EQ(r->materials.at(r->mesh.FM[0]).base_color_image, 0);
}
