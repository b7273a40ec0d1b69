// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "chimera/core/closest_point_index.hpp"
#include "chimera/fabricate/cut_pieces.hpp"
#include "chimera/fabricate/joint_geometry.hpp"
#include "chimera/fabricate/mesh_distance.hpp"
#include "chimera/fabricate/solid_primitives.hpp"
#include "solid_checks.hpp"

using namespace chimera;

namespace {
// A 20 mm square bar along +Y from 0 to 80, cut at y = 40 into two pieces with a joint.
void bar_joint(JointType type, double clearance) {
  Mesh bar = box_solid(Eigen::Vector3d(0, 40, 0), Eigen::Matrix3d::Identity(), Eigen::Vector3d(10, 40, 10));
  std::vector<int> owner(bar.V.rows());
  for (int i = 0; i < bar.V.rows(); ++i) owner[i] = bar.V(i, 1) > 40 ? 1 : 0;
  PieceCut c;
  c.child = 1;
  c.parent = 0;
  c.point = Eigen::Vector3d(0, 40, 0);
  c.normal = Eigen::Vector3d::UnitY();
  c.gap = 1.0;
  c.reach = 50;
  auto pieces = cut_pieces(bar, owner, {c});
  ASSERT_TRUE(pieces.ok()) << pieces.error().what();
  ASSERT_EQ(pieces->size(), 2u);
  JointSite s;
  s.type = type;
  s.point = c.point;
  s.normal = c.normal;
  s.axis = Eigen::Vector3d::UnitX();
  s.radius = 5.0;
  s.gap = c.gap;
  JointGeometryOptions o;
  o.clearance = clearance;
  auto& parent = (*pieces)[0];
  auto& child = (*pieces)[1];
  const double v_parent = test_checks::volume_and_centroid(parent).first;
  ASSERT_TRUE(joint_geometry(parent, child, s, o).ok());
  for (const Mesh* m : {&parent, &child}) EXPECT_EQ(test_checks::watertight_problem(*m), "");
  // The socket took material from the parent, the ball added some to the child.
  EXPECT_LT(test_checks::volume_and_centroid(parent).first, v_parent - 100);
  const Eigen::Vector3d b = joint_centre(s, o);
  const double gap = surface_gap(child, parent, b, 2 * s.radius);
  EXPECT_GE(gap, clearance - 1e-9);
  EXPECT_LT(gap, clearance + 0.2);  // and the mechanism is really that tight
  // The ball is retained: the socket's opening at the cut plane is narrower than the ball.
  const double opening = std::sqrt(std::pow(s.radius + clearance, 2) - std::pow(o.socket_depth * s.radius, 2));
  EXPECT_LT(opening, s.radius);
}
}  // namespace

TEST(JointGeometry, BallAndSocketClosedWithClearance) { bar_joint(JointType::Ball, 0.4); }
TEST(JointGeometry, HingeClosedWithClearance) { bar_joint(JointType::Hinge, 0.5); }

TEST(JointGeometry, PrimitivesAreClosedAndFitted) {
  const Mesh in = sphere_solid(Eigen::Vector3d::Zero(), 2.0, 3, Fit::Inscribed);
  const Mesh out = sphere_solid(Eigen::Vector3d::Zero(), 2.0, 3, Fit::Circumscribed);
  EXPECT_EQ(test_checks::watertight_problem(in), "");
  EXPECT_EQ(test_checks::watertight_problem(out), "");
  EXPECT_LE(in.V.rowwise().norm().maxCoeff(), 2.0 + 1e-12);
  EXPECT_GE(ClosestPointIndex(out.V, out.F).distance(Eigen::Vector3d::Zero()), 2.0 - 1e-12);
  const Mesh cyl = cylinder_solid(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 3), 1.0, 24, Fit::Circumscribed);
  EXPECT_EQ(test_checks::watertight_problem(cyl), "");
  EXPECT_GE(ClosestPointIndex(cyl.V, cyl.F).distance(Eigen::Vector3d(0, 0, 1.5)), 1.0 - 1e-12);
}
