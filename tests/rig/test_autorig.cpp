// SPDX-License-Identifier: GPL-3.0-or-later
// Automatic rigging by template embedding: curve skeleton, templates, embedding, class guess.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "chimera/core/geometry.hpp"
#include "chimera/core/skeleton.hpp"
#include "chimera/core/topology.hpp"
#include "chimera/core/winding_number.hpp"
#include "chimera/io/load.hpp"
#include "chimera/rig/curve_skeleton.hpp"
#include "chimera/rig/embed_skeleton.hpp"
#include "chimera/rig/guess_class.hpp"
#include "chimera/rig/skeleton_templates.hpp"

#include "../shared/bundled_frames.hpp"
#include "../shared/capsule_characters.hpp"

namespace chimera {
namespace {

using Vec3 = Eigen::Vector3d;


using namespace chimera::test_shapes;  // NOLINT

// Inside test independent of the library's winding number: parity of crossings of three rays.
bool inside_by_parity(const MatrixX3d& V, const MatrixX3i& F, const Vec3& p) {
  const Vec3 dirs[3] = {Vec3(0.5773, 0.5774, 0.5775).normalized(), Vec3(-0.3, 0.9, 0.31).normalized(),
                        Vec3(0.2, -0.41, 0.89).normalized()};
  int votes = 0;
  for (const Vec3& d : dirs) {
    int hits = 0;
    for (int f = 0; f < F.rows(); ++f) {
      const Vec3 a = V.row(F(f, 0)).transpose(), b = V.row(F(f, 1)).transpose(), c = V.row(F(f, 2)).transpose();
      const Vec3 e1 = b - a, e2 = c - a, pv = d.cross(e2);
      const double det = e1.dot(pv);
      if (std::abs(det) < 1e-15) continue;
      const Vec3 tv = p - a;
      const double u = tv.dot(pv) / det;
      if (u < 0 || u > 1) continue;
      const Vec3 qv = tv.cross(e1);
      const double v = d.dot(qv) / det;
      if (v < 0 || u + v > 1) continue;
      if (e2.dot(qv) / det > 0) ++hits;
    }
    votes += hits % 2;
  }
  return votes >= 2;
}

const Vec3 joint_pos(const EmbedResult& r, const std::string& name) {
  for (const JointReport& j : r.joints)
    if (j.name == name) return j.position;
  ADD_FAILURE() << "no joint " << name;
  return Vec3::Zero();
}

// Shared checks: a valid skeleton whose inverse binds invert the rest pose, every joint inside
// the mesh (by the library's report and by ray parity), feet on the floor, the head chain rising.
void expect_sound_embedding(const Mesh& m, const EmbedResult& r, const SkeletonTemplate& t) {
  EXPECT_EQ(validate_skeleton(r.skeleton), "");
  ASSERT_EQ(r.joints.size(), static_cast<size_t>(r.skeleton.size()));
  const auto G = rest_global_transforms(r.skeleton);
  const double H = bounding_box(m.V).size().y();
  for (int j = 0; j < r.skeleton.size(); ++j) {
    EXPECT_TRUE(((G[j] * r.skeleton.joints[j].inverse_bind) - Eigen::Matrix4d::Identity()).norm() < 1e-9);
    EXPECT_LT((G[j].block<3, 1>(0, 3) - r.joints[j].position).norm(), 1e-9 * H);
    EXPECT_FALSE(r.skeleton.joints[j].label.empty());
    EXPECT_TRUE(r.joints[j].inside) << r.joints[j].name << " winding " << r.joints[j].winding_number;
    EXPECT_TRUE(inside_by_parity(m.V, m.F, r.joints[j].position)) << r.joints[j].name;
  }
  for (const TemplateJoint& tj : t.joints) {
    if (!tj.foot || r.skeleton.find(tj.name) < 0) continue;
    EXPECT_LT(joint_pos(r, tj.name).y() - bounding_box(m.V).min.y(), 0.08 * H) << tj.name;
  }
  const double head_end = joint_pos(r, "head_end").y();
  EXPECT_GE(head_end, joint_pos(r, "head").y());
  EXPECT_GT(joint_pos(r, "head").y(), joint_pos(r, "neck").y() - 0.02 * H);
  EXPECT_GT(joint_pos(r, "neck").y(), joint_pos(r, "chest").y() - 0.02 * H);
}

// Left and right joints are mirror images through x = 0.
void expect_mirrored(const EmbedResult& r, double tol) {
  for (const JointReport& j : r.joints) {
    if (j.name.size() < 2 || j.name.substr(j.name.size() - 2) != ".L") continue;
    const std::string other = j.name.substr(0, j.name.size() - 2) + ".R";
    const Vec3 q = joint_pos(r, other);
    EXPECT_LT((j.position - Vec3(-q.x(), q.y(), q.z())).norm(), tol) << j.name;
    EXPECT_GT(j.position.x(), 0.0) << j.name << " is on the character's right";
  }
}

// The capsule a point is deepest in (its part label).
std::string part_at(const std::vector<Capsule>& cs, const Vec3& p) {
  double best = 1e300;
  std::string part;
  for (const Capsule& c : cs) {
    const double d = capsule_distance(c, p);
    if (d < best) best = d, part = c.part;
  }
  return part;
}

TEST(Templates, WellFormedMirroredAndLabelled) {
  for (CharacterClass c : {CharacterClass::Humanoid, CharacterClass::Quadruped, CharacterClass::Bird}) {
    const SkeletonTemplate& t = skeleton_template(c);
    EXPECT_EQ(t.character_class, c);
    EXPECT_EQ(validate_template(t), "") << to_string(c);
    const Skeleton s = template_skeleton(t);
    EXPECT_EQ(validate_skeleton(s), "");
    EXPECT_EQ(s.roots().size(), 1u);
    const auto G = rest_global_transforms(s);
    for (int j = 0; j < t.size(); ++j) {
      EXPECT_LT((G[j].block<3, 1>(0, 3) - t.joints[j].position).norm(), 1e-12);
      // Labels come from the project vocabulary.
      const std::string& l = t.joints[j].label;
      static const std::vector<std::string> vocab = {"torso", "neck", "head", "tail", "arm.L", "arm.R",
                                                     "leg.L", "leg.R", "foreleg.L", "foreleg.R",
                                                     "hindleg.L", "hindleg.R", "wing.L", "wing.R"};
      EXPECT_NE(std::find(vocab.begin(), vocab.end(), l), vocab.end()) << l;
    }
    // Height 1 on the floor.
    double lo = 1e9, hi = -1e9;
    for (const TemplateJoint& tj : t.joints) lo = std::min(lo, tj.position.y()), hi = std::max(hi, tj.position.y());
    EXPECT_NEAR(lo, 0.0, 1e-12);
    EXPECT_NEAR(hi, c == CharacterClass::Quadruped ? 0.85 : (c == CharacterClass::Bird ? 0.92 : 1.0), 1e-12);
  }
  const SkeletonTemplate& q = skeleton_template(CharacterClass::Quadruped);
  EXPECT_GE(q.find("front_toe.L"), 0);
  EXPECT_EQ(q.joints[q.find("thigh.R")].label, "hindleg.R");
  const SkeletonTemplate& b = skeleton_template(CharacterClass::Bird);
  EXPECT_EQ(b.joints[b.find("hand.L")].label, "wing.L");
}

TEST(Templates, ValidationCatchesBrokenMirror) {
  SkeletonTemplate t = skeleton_template(CharacterClass::Humanoid);
  t.joints[t.find("hand.L")].position.x() += 0.01;
  EXPECT_NE(validate_template(t), "");
  t = skeleton_template(CharacterClass::Humanoid);
  t.joints[3].parent = 5;
  EXPECT_NE(validate_template(t), "");
}

TEST(MarchingTetrahedra, StickFigureIsClosedManifold) {
  const Mesh m = mesh_capsules(stick_humanoid(), 0.02);
  const TopologyReport t = analyze_topology(m.F, m.num_vertices());
  EXPECT_TRUE(t.closed());
  EXPECT_TRUE(t.manifold());
  EXPECT_TRUE(t.oriented());
  EXPECT_EQ(t.components, 1);
  EXPECT_EQ(t.genus, 0);
  EXPECT_GT(signed_volume(m.V, m.F), 0.0);
}

TEST(CurveSkeleton, RejectsOpenAndFlatMeshes) {
  // The stick figure with one face removed: open.
  Mesh open = mesh_capsules(stick_humanoid(), 0.04);
  open.F.conservativeResize(open.F.rows() - 1, 3);
  Result<CurveSkeleton> r = curve_skeleton(open.V, open.F);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, ErrorKind::BadInput);
  EXPECT_NE(r.error().message.find("not closed"), std::string::npos) << r.error().message;

  // A closed "pillow" of zero volume: two copies of a flat square, back to back.
  Mesh flat;
  flat.V.resize(5, 3);
  flat.V << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0.5, 0.5, 0;
  flat.F.resize(8, 3);
  flat.F << 0, 1, 4, 1, 2, 4, 2, 3, 4, 3, 0, 4, 1, 0, 4, 2, 1, 4, 3, 2, 4, 0, 3, 4;
  r = curve_skeleton(flat.V, flat.F);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, ErrorKind::BadInput);

  Result<EmbedResult> e = embed_skeleton(open.V, open.F, skeleton_template(CharacterClass::Humanoid));
  EXPECT_FALSE(e.ok());
  // Two components.
  Mesh two = mesh_capsules({{Vec3(0, 0, 0), Vec3(0, 1, 0), 0.1, "a"}, {Vec3(1, 0, 0), Vec3(1, 1, 0), 0.1, "b"}}, 0.04);
  r = curve_skeleton(two.V, two.F);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("components"), std::string::npos) << r.error().message;
}

TEST(CurveSkeleton, NodesInsideAndEveryPointAssigned) {
  const Mesh m = mesh_capsules(stick_humanoid(), 0.025);
  Result<CurveSkeleton> cs = curve_skeleton(m.V, m.F);
  ASSERT_TRUE(cs.ok()) << cs.error().what();
  EXPECT_GT(cs->num_nodes(), 20);
  std::vector<int> seen(cs->surface.rows(), 0);
  for (const auto& vs : cs->vertices)
    for (int v : vs) ++seen[v];
  for (int c : seen) EXPECT_EQ(c, 1);
  int inside = 0;
  for (int i = 0; i < cs->num_nodes(); ++i) inside += winding_number(m.V, m.F, cs->P.row(i).transpose()) > 0.5;
  EXPECT_GE(inside, cs->num_nodes() * 95 / 100);
  // A tree: as many edges as nodes minus one (the stick figure has genus 0).
  EXPECT_EQ(cs->E.rows(), cs->num_nodes() - 1);
}

TEST(EmbedSkeleton, StickHumanoid) {
  const std::vector<Capsule> cs = stick_humanoid();
  const Mesh m = mesh_capsules(cs, 0.02);
  const SkeletonTemplate& t = skeleton_template(CharacterClass::Humanoid);
  Result<EmbedResult> r = embed_skeleton(m.V, m.F, t);
  ASSERT_TRUE(r.ok()) << r.error().what();
  EXPECT_EQ(r->skeleton.size(), t.size());
  EXPECT_TRUE(r->dropped.empty());
  expect_sound_embedding(m, *r, t);
  expect_mirrored(*r, 0.05 * 1.8);
  // Legs in legs, arms in arms, head in the head.
  for (const std::string side : {".L", ".R"}) {
    for (const std::string j : {"shin", "foot", "toe"}) EXPECT_EQ(part_at(cs, joint_pos(*r, j + side)), "leg" + side) << j;
    for (const std::string j : {"forearm", "hand", "hand_end"})
      EXPECT_EQ(part_at(cs, joint_pos(*r, j + side)), "arm" + side) << j;
    // The elbow between shoulder and hand, the knee between hip and foot.
    EXPECT_GT(joint_pos(*r, "shin" + side).y(), joint_pos(*r, "foot" + side).y());
    EXPECT_LT(joint_pos(*r, "shin" + side).y(), joint_pos(*r, "thigh" + side).y());
  }
  EXPECT_EQ(part_at(cs, joint_pos(*r, "head_end")), "head");
  EXPECT_EQ(part_at(cs, joint_pos(*r, "hips")), "torso");
  EXPECT_EQ(part_at(cs, joint_pos(*r, "spine")), "torso");
  // The knee lands near the capsule joint at y = 0.52 (within a tenth of the leg).
  EXPECT_NEAR(joint_pos(*r, "shin.L").y(), 0.52, 0.1);
}

TEST(EmbedSkeleton, StickQuadruped) {
  const std::vector<Capsule> cs = stick_quadruped();
  const Mesh m = mesh_capsules(cs, 0.02);
  const SkeletonTemplate& t = skeleton_template(CharacterClass::Quadruped);
  Result<EmbedResult> r = embed_skeleton(m.V, m.F, t);
  ASSERT_TRUE(r.ok()) << r.error().what();
  EXPECT_TRUE(r->dropped.empty());  // the tail is there
  expect_sound_embedding(m, *r, t);
  expect_mirrored(*r, 0.05);
  for (const std::string side : {".L", ".R"}) {
    EXPECT_EQ(part_at(cs, joint_pos(*r, "front_foot" + side)), "foreleg" + side);
    EXPECT_EQ(part_at(cs, joint_pos(*r, "front_toe" + side)), "foreleg" + side);
    EXPECT_EQ(part_at(cs, joint_pos(*r, "foot" + side)), "hindleg" + side);
    EXPECT_EQ(part_at(cs, joint_pos(*r, "toe" + side)), "hindleg" + side);
  }
  EXPECT_EQ(part_at(cs, joint_pos(*r, "tail_end")), "tail");
  EXPECT_EQ(part_at(cs, joint_pos(*r, "head_end")), "head");
}

TEST(EmbedSkeleton, MissingTailIsDropped) {
  std::vector<Capsule> cs = stick_quadruped();
  cs.pop_back();  // no tail
  const Mesh m = mesh_capsules(cs, 0.02);
  Result<EmbedResult> r = embed_skeleton(m.V, m.F, skeleton_template(CharacterClass::Quadruped));
  ASSERT_TRUE(r.ok()) << r.error().what();
  EXPECT_EQ(r->dropped.size(), 3u);
  EXPECT_EQ(r->skeleton.find("tail_end"), -1);
  for (const JointReport& j : r->joints) EXPECT_TRUE(j.inside) << j.name;
}

TEST(GuessClass, StickFigures) {
  const Mesh h = mesh_capsules(stick_humanoid(), 0.025);
  Result<ClassGuess> g = guess_class(h.V, h.F);
  ASSERT_TRUE(g.ok()) << g.error().what();
  EXPECT_EQ(g->character_class, CharacterClass::Humanoid) << g->reason;
  EXPECT_EQ(g->feet, 2);
  const Mesh q = mesh_capsules(stick_quadruped(), 0.025);
  g = guess_class(q.V, q.F);
  ASSERT_TRUE(g.ok()) << g.error().what();
  EXPECT_EQ(g->character_class, CharacterClass::Quadruped) << g->reason;
  EXPECT_EQ(g->feet, 4);
  EXPECT_GT(g->confidence, 0.5);
}

// The bundled unrigged meshes in the hand-found frame (tests/shared/bundled_frames.hpp), on y = 0.
Mesh load_normalized(const std::string& name) {
  Result<RiggedModel> m = io::load_model(std::filesystem::path(CHIMERA_DATA_DIR) / name / (name + ".off"));
  if (!m.ok()) {
    ADD_FAILURE() << m.error().what();
    return {};
  }
  Mesh mesh = m->mesh;
  mesh.V = (mesh.V * normalizing_rotation(name).transpose()).eval();
  const Box b = bounding_box(mesh.V);
  const Eigen::RowVector3d shift(0.5 * (b.min.x() + b.max.x()), b.min.y(), 0.5 * (b.min.z() + b.max.z()));
  mesh.V.rowwise() -= shift;
  return mesh;
}

// CGAL's flow used to order its edge collapses by heap address: the skeleton then depended on
// what the process had allocated and freed before. Fragment the heap between two runs.
TEST(CurveSkeleton, IndependentOfTheHeapLayout) {
  const Mesh m = load_normalized("elephant");
  ASSERT_GT(m.num_faces(), 0);
  Result<CurveSkeleton> a = curve_skeleton(m.V, m.F);
  ASSERT_TRUE(a.ok()) << a.error().what();
  std::mt19937 rng(3);
  std::vector<std::unique_ptr<char[]>> junk;
  for (int i = 0; i < 40000; ++i) junk.emplace_back(new char[16 + rng() % 240]);
  std::shuffle(junk.begin(), junk.end(), rng);
  junk.resize(junk.size() / 2);  // frees half the blocks, in random address order
  Result<CurveSkeleton> b = curve_skeleton(m.V, m.F);
  ASSERT_TRUE(b.ok()) << b.error().what();
  ASSERT_EQ(a->num_nodes(), b->num_nodes());
  EXPECT_TRUE(a->P == b->P);
  ASSERT_EQ(a->E.rows(), b->E.rows());
  EXPECT_TRUE(a->E == b->E);
  EXPECT_EQ(a->vertices, b->vertices);
}

struct Bundled {
  const char* name;
  CharacterClass cls;
};

class BundledMesh : public ::testing::TestWithParam<Bundled> {};

TEST_P(BundledMesh, EmbedsInsideWithLimbsInPlace) {
  const Bundled b = GetParam();
  const Mesh m = load_normalized(b.name);
  ASSERT_GT(m.num_faces(), 0);
  const SkeletonTemplate& t = skeleton_template(b.cls);
  Result<EmbedResult> r = embed_skeleton(m.V, m.F, t);
  ASSERT_TRUE(r.ok()) << r.error().what();
  // The per-model report: cost, joints inside, and the positions (bit-identical across runs).
  std::printf("%s: cost %.17g, %d of %zu joints inside\n", b.name, r->cost, r->num_inside(), r->joints.size());
  for (const JointReport& j : r->joints)
    std::printf("  %-14s %-10s %s (%.4f %.4f %.4f) winding %.3f%s\n", j.name.c_str(), j.label.c_str(),
                j.inside ? "in " : "OUT", j.position.x(), j.position.y(), j.position.z(), j.winding_number,
                j.moved_inside ? " moved" : "");
  expect_sound_embedding(m, *r, t);
  const double H = bounding_box(m.V).size().y();
  // Sides: the far half of every limb (hands, feet, wing tips) left of its .R twin.
  for (const TemplateJoint& tj : t.joints) {
    if (tj.position.x() <= 0.0 || r->skeleton.find(tj.name) < 0) continue;
    const bool far_half = t.children(t.find(tj.name)).size() <= 1 &&
                          (tj.foot || t.children(t.find(tj.name)).empty() ||
                           t.joints[t.children(t.find(tj.name))[0]].foot ||
                           t.children(t.children(t.find(tj.name))[0]).empty());
    if (!far_half) continue;
    EXPECT_GT(joint_pos(*r, tj.name).x(), joint_pos(*r, t.joints[tj.mirror].name).x()) << tj.name;
  }
  if (b.cls == CharacterClass::Quadruped) {
    // Fore feet in front of hind feet, the head in front of the body.
    EXPECT_GT(joint_pos(*r, "front_toe.L").z(), joint_pos(*r, "toe.L").z() + 0.1 * H);
    EXPECT_GT(joint_pos(*r, "head").z(), joint_pos(*r, "chest").z());
    EXPECT_LT(joint_pos(*r, "hips").z(), joint_pos(*r, "chest").z());
  } else {
    // The armadillo's raised hands and ears reach above its head, whose end (the top of the
    // snout) is at 0.847 H: 0.8 H still fails a head embedded in the shoulders or an arm.
    EXPECT_GT(joint_pos(*r, "head_end").y(), 0.8 * H);
    EXPECT_GT(joint_pos(*r, "head_end").y(), joint_pos(*r, "shoulder.L").y() + 0.05 * H);
    EXPECT_GT(joint_pos(*r, "chest").y(), joint_pos(*r, "hips").y());
    EXPECT_LT(joint_pos(*r, "hips").y(), 0.6 * H);
    EXPECT_GT(joint_pos(*r, "hips").y(), 0.3 * H);
  }
  if (b.cls == CharacterClass::Bird) {
    EXPECT_LT(joint_pos(*r, "tail_end").z(), joint_pos(*r, "hips").z() - 0.15 * H);
    EXPECT_GT(joint_pos(*r, "head_end").z(), joint_pos(*r, "hips").z() + 0.15 * H);
  }
}

INSTANTIATE_TEST_SUITE_P(Rig, BundledMesh,
                         ::testing::Values(Bundled{"man", CharacterClass::Humanoid},
                                           Bundled{"armadillo", CharacterClass::Humanoid},
                                           Bundled{"camel", CharacterClass::Quadruped},
                                           Bundled{"elephant", CharacterClass::Quadruped},
                                           Bundled{"dino", CharacterClass::Bird}),
                         [](const auto& info) { return std::string(info.param.name); });

class BundledGuess : public ::testing::TestWithParam<Bundled> {};

TEST_P(BundledGuess, GuessesTheExpectedClass) {
  const Bundled b = GetParam();
  const Mesh m = load_normalized(b.name);
  ASSERT_GT(m.num_faces(), 0);
  Result<ClassGuess> g = guess_class(m.V, m.F);
  ASSERT_TRUE(g.ok()) << g.error().what();
  EXPECT_EQ(g->character_class, b.cls) << g->reason;
  EXPECT_GT(g->confidence, 0.5) << g->reason;
}

INSTANTIATE_TEST_SUITE_P(Rig, BundledGuess,
                         ::testing::Values(Bundled{"man", CharacterClass::Humanoid},
                                           Bundled{"camel", CharacterClass::Quadruped},
                                           Bundled{"dino", CharacterClass::Bird}),
                         [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace chimera
