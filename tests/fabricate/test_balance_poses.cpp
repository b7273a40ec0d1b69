// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "chimera/fabricate/balance_poses.hpp"
#include "chimera/fabricate/settle_pose.hpp"
#include "chimera/fabricate/solid_boolean.hpp"
#include "chimera/fabricate/solid_primitives.hpp"
#include "solid_checks.hpp"

using namespace chimera;

// A body 60 long on one leg left of its middle: the centre of mass overhangs the foot, so it
// only stands once the right end is hollowed.
TEST(BalancePoses, CarvingMovesTheCentreOfMassOverTheSupport) {
  const Mesh body = box_solid(Eigen::Vector3d(30, 20, 0), Eigen::Matrix3d::Identity(), Eigen::Vector3d(30, 10, 10));
  const Mesh leg = box_solid(Eigen::Vector3d(18, 5.5, 0), Eigen::Matrix3d::Identity(), Eigen::Vector3d(10, 5.5, 10));
  auto torso = solid_boolean(body, leg, BooleanOp::Union);
  ASSERT_TRUE(torso.ok());
  std::vector<Mesh> pieces{*torso};
  Eigen::Matrix4d tilt = Eigen::Matrix4d::Identity();  // a second pose: turned about the vertical
  tilt.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitY()).toRotationMatrix();
  std::vector<PiecePose> poses{{Eigen::Matrix4d::Identity()}, {tilt}};
  BalanceOptions o;
  o.voxel = 1.5;
  auto r = balance_poses(pieces, poses, o);
  ASSERT_TRUE(r.ok()) << r.error().what();
  ASSERT_EQ(r->poses.size(), 2u);
  for (const auto& p : r->poses) {
    EXPECT_LT(p.margin_before, 0);
    EXPECT_GE(p.margin_after, o.min_margin);
  }
  EXPECT_TRUE(r->failing.empty());
  EXPECT_GT(r->carved_volume, 0);
  // Independent check: carve the void out of the solid, then its centre of mass in each pose
  // must lie over the foot's footprint.
  EXPECT_EQ(test_checks::watertight_problem(r->voids[0]), "");
  auto carved = solid_boolean(*torso, r->voids[0], BooleanOp::Difference);
  ASSERT_TRUE(carved.ok()) << carved.error().what();
  const auto [vol, com] = test_checks::volume_and_centroid(*carved);
  EXPECT_NEAR(vol, test_checks::volume_and_centroid(*torso).first - r->carved_volume, 1e-6 * vol);
  for (const auto& pose : poses) {
    const Eigen::Matrix4d& T = pose[0];
    const Eigen::Vector3d c = T.topLeftCorner<3, 3>() * com + T.topRightCorner<3, 1>();
    std::vector<Eigen::Vector2d> foot;
    for (int i = 0; i < carved->V.rows(); ++i) {
      const Eigen::Vector3d q = T.topLeftCorner<3, 3>() * carved->V.row(i).transpose() + T.topRightCorner<3, 1>();
      if (q.y() < 1.0 + 1e-9) foot.emplace_back(q.x(), q.z());
    }
    EXPECT_GT(test_checks::hull_depth(foot, Eigen::Vector2d(c.x(), c.z())), 0.5);
  }
}

TEST(BalancePoses, ImpossiblePoseIsNamed) {
  // A pole on a tiny foot far from its centre: no carving inside the pole can bring it over.
  const Mesh pole = box_solid(Eigen::Vector3d(40, 10, 0), Eigen::Matrix3d::Identity(), Eigen::Vector3d(40, 5, 5));
  const Mesh foot = box_solid(Eigen::Vector3d(1, 2.5, 0), Eigen::Matrix3d::Identity(), Eigen::Vector3d(1, 2.6, 1));
  auto m = solid_boolean(pole, foot, BooleanOp::Union);
  ASSERT_TRUE(m.ok());
  auto r = balance_poses({*m}, {{Eigen::Matrix4d::Identity()}});
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->failing, std::vector<int>{0});
  EXPECT_LT(r->poses[0].margin_after, 0);
}

TEST(SettlePose, TipsOntoTheThirdLeg) {
  // Three feet, one 2 mm short: the body tips about the other two onto it.
  MatrixX3d P(4, 3);
  P << 0, 0, 0, 20, 0, 0, 10, 2, 15, 10, 10, 5;
  const auto s = settle_pose(P, Eigen::Vector3d(10, 8, 7));
  EXPECT_TRUE(s.ok);
  EXPECT_GT(s.tilt_deg, 5);
  EXPECT_LT(s.tilt_deg, 10);
  const Eigen::Vector3d q = s.transform.topLeftCorner<3, 3>() * Eigen::Vector3d(10, 2, 15) + s.transform.topRightCorner<3, 1>();
  EXPECT_NEAR(q.y(), 0.0, 1e-9);
}
