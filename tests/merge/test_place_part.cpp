// SPDX-License-Identifier: GPL-3.0-or-later
// Placing parts (replace onto a loop, insert at a cut-open site) and exchanging labelled parts
// between segmented synthetic characters, pairs included; the bad-input cases of merge_part.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <set>

#include "chimera/core/self_intersection.hpp"
#include "chimera/core/topology.hpp"
#include "chimera/merge/merge_part.hpp"
#include "chimera/merge/place_part.hpp"
#include "rigged_characters.hpp"

using namespace chimera;
using Eigen::Vector3d;

namespace {

// A flat elliptic disk (semi-axes a along x, b along y, k rim vertices, a centre fan) moved by T.
Mesh ellipse_disk(int k, double a, double b, const Similarity& T = {}) {
  Mesh m;
  m.V.resize(k + 1, 3);
  for (int i = 0; i < k; ++i) {
    const double t = 2 * M_PI * i / k;
    m.V.row(i) = T(Vector3d(a * std::cos(t), b * std::sin(t), 0)).transpose();
  }
  m.V.row(k) = T(Vector3d::Zero()).transpose();
  m.F.resize(k, 3);
  for (int i = 0; i < k; ++i) m.F.row(i) << k, i, (i + 1) % k;
  return m;
}

void expect_valid(const RiggedModel& m) {
  EXPECT_EQ(validate_model(m), "");
  const TopologyReport t = analyze_topology(m.mesh.F, m.mesh.num_vertices());
  EXPECT_TRUE(t.closed());
  EXPECT_TRUE(t.manifold());
  EXPECT_TRUE(t.oriented());
  EXPECT_EQ(t.components, 1);
  EXPECT_EQ(t.genus, 0);
  EXPECT_TRUE(self_intersecting_faces(m.mesh.V, m.mesh.F, 1).empty());
  EXPECT_EQ(validate_weights(m.weights, 1e-9), "");
  for (int v = 0; v < m.weights.outerSize(); ++v)
    for (SkinWeights::InnerIterator it(m.weights, v); it; ++it) ASSERT_GE(it.value(), 0.0);
}

// The parts cover every face exactly once.
void expect_partition(const RiggedModel& m) {
  std::vector<int> count(m.mesh.num_faces(), 0);
  for (const Part& p : m.meta.parts)
    for (int f : p.faces) ++count[f];
  for (int f = 0; f < m.mesh.num_faces(); ++f) ASSERT_EQ(count[f], 1) << "face " << f;
}

std::set<int> as_set(const std::vector<int>& v) { return {v.begin(), v.end()}; }

std::string message(const Result<PartMergeResult>& r) { return r.ok() ? "(no error)" : r.error().what(); }

test::CharacterSpec limb_spec(const std::string& label, const std::string& prefix) {
  test::CharacterSpec s;
  s.top_label = label;
  s.top_prefix = prefix;
  s.top_k = 12;
  s.top_radius = 0.12;
  s.top_length = 1.0;
  s.body_k = 12;
  s.body_radius = 0.12;
  s.body_length = 1.0;
  return s;
}

// The plain character with a pair of arms (labels arm.L at +x, arm.R at -x) inserted at body1.
RiggedModel armed_character() {
  PartMergeOptions o;
  o.at_joint = "body1";
  o.scale_to_body = false;
  o.user_scale = 2.0;
  auto left = merge_part(test::character(), test::character(limb_spec("arm.L", "armL")), "arm.L", o);
  if (!left.ok()) return {};
  auto both = merge_part(left->model, test::character(limb_spec("arm.R", "armR")), "arm.R", o);
  if (!both.ok()) return {};
  return std::move(both->model);
}

}  // namespace

TEST(PlacePart, LoopFrameOfATiltedEllipse) {
  const Similarity T{1.0, Eigen::AngleAxisd(0.7, Vector3d(1, 2, 0.5).normalized()).toRotationMatrix(),
                     Vector3d(0.5, -1, 2)};
  const Mesh d = ellipse_disk(64, 2.0, 1.0, T);
  std::vector<int> loop(64);
  for (int i = 0; i < 64; ++i) loop[i] = i;
  const LoopFrame f = loop_frame(d, loop);
  EXPECT_LT((f.centroid - T.t).norm(), 1e-9);
  EXPECT_NEAR(std::abs(f.normal.dot(T.R.col(2))), 1.0, 1e-9);
  EXPECT_NEAR(std::abs(f.axis.dot(T.R.col(0))), 1.0, 1e-9);
  EXPECT_NEAR(f.anisotropy, 2.0, 1e-6);
  EXPECT_NEAR(f.radius, std::sqrt(2.5), 1e-9);
  // Either direction of the loop gives the same frame: the normal follows the mesh, not the list.
  std::reverse(loop.begin(), loop.end());
  EXPECT_LT((loop_frame(d, loop).normal - f.normal).norm(), 1e-12);
}

TEST(PlacePart, OnLoopUndoesASimilarity) {
  // main: an elliptic opening; the part: the same loop facing it, moved by S (its twist about the
  // normal under 45 degrees, so the principal axes are aligned, with the right sign).
  const Mesh main = ellipse_disk(40, 1.5, 0.8);
  Mesh flipped = main;
  flipped.F.col(1).swap(flipped.F.col(2));  // faces the other way: the part's side of the seam
  const Similarity S{0.6, Eigen::AngleAxisd(0.6, Vector3d(0.3, -1, 0.4).normalized()).toRotationMatrix(),
                     Vector3d(3, 1, -2)};
  Mesh part = flipped;
  for (int v = 0; v < part.num_vertices(); ++v) part.V.row(v) = S(main.V.row(v).transpose()).transpose();
  std::vector<int> loop(40);
  for (int i = 0; i < 40; ++i) loop[i] = i;
  const Similarity P = place_on_loop(loop_frame(part, loop), loop_frame(main, loop));
  EXPECT_NEAR(P.s, 1 / 0.6, 1e-9);
  for (int v = 0; v < part.num_vertices(); ++v)
    EXPECT_LT((P(part.V.row(v).transpose()) - main.V.row(v).transpose()).norm(), 1e-9) << v;

  // A round loop has no axis to align: the least rotation, normal against normal.
  const Mesh round = ellipse_disk(40, 1.0, 1.0);
  const LoopFrame pf = loop_frame(part, loop), mf = loop_frame(round, loop);
  const Similarity Q = place_on_loop(pf, mf);
  EXPECT_LT((Q.R * pf.normal + mf.normal).norm(), 1e-9);
  EXPECT_LT((Q(pf.centroid) - mf.centroid).norm(), 1e-9);
  EXPECT_NEAR(Q.s, mf.radius / pf.radius, 1e-12);
}

TEST(PlacePart, MirroredAndUserSimilarities) {
  const Similarity U = user_similarity(2.0, Vector3d(0, 90, 0), Vector3d(1, 0, 0), Vector3d(0, 0, 5));
  EXPECT_LT((U(Vector3d(0, 0, 5)) - Vector3d(1, 0, 5)).norm(), 1e-12);  // the pivot stays (then moves by t)
  EXPECT_LT((U(Vector3d(0, 0, 6)) - Vector3d(3, 0, 5)).norm(), 1e-12);  // +z turns to +x, doubled
  const Similarity A{1.5, Eigen::AngleAxisd(0.4, Vector3d(1, 1, 0).normalized()).toRotationMatrix(), Vector3d(1, 2, 3)};
  const Similarity B = A.mirrored_x();
  const Vector3d x(0.3, -0.7, 1.1), mx(-0.3, -0.7, 1.1);
  const Vector3d ax = A(x);
  EXPECT_LT((B(mx) - Vector3d(-ax.x(), ax.y(), ax.z())).norm(), 1e-12);
  EXPECT_NEAR(B.R.determinant(), 1.0, 1e-12);
}

TEST(PlacePart, AttachSiteLeavesTheBody) {
  const RiggedModel c = test::character();
  ASSERT_TRUE(c.rigged());
  const Vector3d origin(0, 0, -1.35);
  auto s = attach_site(c.mesh, origin, Vector3d::UnitX());
  ASSERT_TRUE(s.ok()) << s.error().what();
  EXPECT_NEAR(s->point.x(), 0.4, 0.02);
  EXPECT_NEAR(s->point.z(), -1.35, 1e-9);
  EXPECT_GT(s->normal.x(), 0.95);
  EXPECT_NEAR(s->distance, s->point.x(), 1e-12);
  // From outside, looking away from the body, nothing is left.
  EXPECT_FALSE(attach_site(c.mesh, Vector3d(2, 0, -1), Vector3d::UnitX()).ok());
  EXPECT_FALSE(attach_site(c.mesh, origin, Vector3d::Zero()).ok());
}

TEST(PlacePart, OpenHoleCutsOneSimpleLoop) {
  const RiggedModel c = test::character();
  ASSERT_TRUE(c.rigged());
  auto s = attach_site(c.mesh, Vector3d(0, 0, -1.35), Vector3d::UnitX());
  ASSERT_TRUE(s.ok());
  MatrixX3d outline(20, 3);
  for (int i = 0; i < 20; ++i) {
    const double t = 2 * M_PI * i / 20;
    outline.row(i) = (s->point + Vector3d(0, 0.25 * std::cos(t), 0.25 * std::sin(t))).transpose();
  }
  auto h = open_hole(c, *s, outline);
  ASSERT_TRUE(h.ok()) << h.error().what();
  const Mesh& m = h->model.mesh;
  EXPECT_EQ(m.num_faces() + static_cast<int>(h->removed_faces.size()), c.mesh.num_faces());
  EXPECT_GT(h->removed_faces.size(), 4u);
  const auto loops = boundary_loops(m.F, m.num_vertices());
  ASSERT_EQ(loops.size(), 1u);  // the character was closed
  const TopologyReport t = analyze_topology(m.F, m.num_vertices());
  EXPECT_TRUE(t.manifold());
  EXPECT_EQ(t.nonmanifold_vertices, 0);
  EXPECT_EQ(t.components, 1);
  // The hole is simple (no vertex twice) and lies on the +x side, inside the footprint's reach.
  EXPECT_EQ(as_set(h->loop).size(), h->loop.size());
  bool found = false;
  for (const auto& l : loops) found |= as_set(l) == as_set(h->loop);
  EXPECT_TRUE(found);
  for (int v : h->loop) {
    EXPECT_GT(m.V(v, 0), 0.2);
    EXPECT_LT((m.V.row(v).transpose() - s->point).norm(), 0.45);
  }
  // Recorded on the host part, with the host on its left.
  ASSERT_EQ(h->host_part, 0);
  EXPECT_EQ(h->model.meta.parts[0].boundary_loops.size(), c.meta.parts[0].boundary_loops.size() + 1);
  EXPECT_EQ(h->model.meta.parts[0].boundary_loops.back(), h->loop);
  EXPECT_EQ(h->model.skeleton.size(), c.skeleton.size());
}

TEST(MergePart, ReplaceHead) {
  const RiggedModel main = test::character();
  test::CharacterSpec ds;
  ds.top_prefix = "skull";
  ds.top_k = 12;
  ds.top_radius = 0.22;
  ds.top_length = 1.0;
  const RiggedModel donor = test::character(ds);
  ASSERT_TRUE(main.rigged() && donor.rigged());
  auto r = merge_part(main, donor, "head");
  ASSERT_TRUE(r.ok()) << message(r);
  const RiggedModel& m = r->model;
  expect_valid(m);
  expect_partition(m);
  ASSERT_EQ(r->steps.size(), 1u);
  const PartMergeStep& st = r->steps[0];
  EXPECT_EQ(st.onto_label, "head");
  // The donor's head loop is the donor's torso ring (radius 0.4 too, but smoothed a little by
  // its own seam, whose loop was warped onto the torso's): scale about 1.
  EXPECT_NEAR(st.placement.s, 1.0, 0.05);
  EXPECT_GT(st.seam.faces, 0);
  EXPECT_TRUE(st.naive_compared);
  EXPECT_GE(st.seam.min_angle_deg, st.naive_seam.min_angle_deg - 1e-9);
  // Joints: main's body, then the donor's head.
  ASSERT_EQ(m.skeleton.size(), 5);
  EXPECT_GE(m.skeleton.find("skull0"), 0);
  EXPECT_LT(m.skeleton.find("head0"), 0);
  ASSERT_EQ(m.clips.size(), 1u);
  EXPECT_EQ(m.clips[0].name, "bend");
  // Parts: torso and the new head, sharing one loop in opposite directions.
  ASSERT_EQ(m.meta.parts.size(), 2u);
  EXPECT_EQ(m.meta.parts[0].label, "torso");
  EXPECT_EQ(m.meta.parts[1].label, "head");
  ASSERT_EQ(m.meta.parts[0].boundary_loops.size(), 1u);
  ASSERT_FALSE(m.meta.parts[1].boundary_loops.empty());
  std::vector<int> back = m.meta.parts[1].boundary_loops[0];
  std::reverse(back.begin(), back.end());
  EXPECT_EQ(back, m.meta.parts[0].boundary_loops[0]);
  // The donor's head (12-gon) is what is on top now.
  EXPECT_GT(m.mesh.V.col(2).maxCoeff(), 0.3 + 1.0 - 0.05);
  EXPECT_LT(m.mesh.V.col(2).maxCoeff(), 0.3 + 1.0 + 0.2);

  // And the result can be merged into again.
  auto again = merge_part(m, main, "head");
  ASSERT_TRUE(again.ok()) << message(again);
  expect_valid(again->model);
  expect_partition(again->model);
}

TEST(MergePart, InsertAPairMirrorSymmetrically) {
  const RiggedModel donor = armed_character();
  ASSERT_TRUE(donor.rigged());
  expect_valid(donor);
  expect_partition(donor);
  ASSERT_EQ(find_parts(donor.meta, "arm").size(), 2u);

  const RiggedModel main = test::character();
  PartMergeOptions o;
  o.at_joint = "body0";
  o.user_euler_deg = Vector3d(0, 0, 20);  // about z: mirrored to -20 on the right
  auto r = merge_part(main, donor, "arm", o);
  ASSERT_TRUE(r.ok()) << message(r);
  const RiggedModel& m = r->model;
  expect_valid(m);
  expect_partition(m);
  ASSERT_EQ(r->steps.size(), 2u);
  EXPECT_EQ(r->steps[0].part_label, "arm.L");
  EXPECT_EQ(r->steps[1].part_label, "arm.R");
  EXPECT_EQ(m.skeleton.size(), 5 + 2 * 2);
  EXPECT_EQ(m.meta.parts.size(), 4u);
  EXPECT_EQ(r->steps[0].attach_joint, "body0");
  EXPECT_EQ(r->steps[1].attach_joint, "body0");
  // The right arm's placement is the left's mirror image (up to the triangulations of the two
  // holes, which are not mirror images of each other).
  const Similarity L = r->steps[0].placement, R = r->steps[1].placement, ML = L.mirrored_x();
  EXPECT_NEAR(R.s, L.s, 1e-9);
  EXPECT_LT((R.R - ML.R).norm(), 0.08);
  EXPECT_LT((R.t - ML.t).norm(), 0.05);
  // Each arm on its own side.
  for (int p : {2, 3}) {
    double x = 0;
    int n = 0;
    for (int f : m.meta.parts[p].faces)
      for (int k = 0; k < 3; ++k) x += m.mesh.V(m.mesh.F(f, k), 0), ++n;
    EXPECT_GT((m.meta.parts[p].label == "arm.L" ? x : -x) / n, 0.4) << m.meta.parts[p].label;
  }
}

TEST(MergePart, BadInput) {
  const RiggedModel main = test::character();
  const RiggedModel donor = test::character();
  PartMergeOptions o;
  o.main_file = "main.glb";
  o.part_file = "part.glb";

  auto r = merge_part(main, donor, "wing", o);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().file, "part.glb");
  EXPECT_NE(r.error().message.find("'wing'"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("torso, head"), std::string::npos) << r.error().message;

  PartMergeOptions onto = o;
  onto.onto = "tail";
  r = merge_part(main, donor, "head", onto);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().file, "main.glb");
  EXPECT_NE(r.error().message.find("'tail'"), std::string::npos) << r.error().message;

  PartMergeOptions at = o;
  at.at_joint = "nope";
  r = merge_part(main, donor, "head", at);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("'nope'"), std::string::npos) << r.error().message;

  PartMergeOptions far = o;
  far.user_translation = Vector3d(50, 0, 0);
  r = merge_part(main, donor, "head", far);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().file, "part.glb");
  EXPECT_NE(r.error().message.find("too far apart"), std::string::npos) << r.error().message;

  PartMergeOptions into = o;
  into.user_euler_deg = Vector3d(180, 0, 0);  // the head turned down into the body
  r = merge_part(main, donor, "head", into);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("intersect"), std::string::npos) << r.error().message;

  // A part that meets nothing: a loose closed piece.
  const RiggedModel loose = test::with_loose_piece(donor, "horn");
  r = merge_part(main, loose, "horn", o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("no boundary"), std::string::npos) << r.error().message;

  RiggedModel bare = donor;
  bare.meta.parts.clear();
  r = merge_part(main, bare, "head", o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("no parts"), std::string::npos) << r.error().message;
}
