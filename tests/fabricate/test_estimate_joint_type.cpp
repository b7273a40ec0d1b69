// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "chimera/fabricate/estimate_joint_type.hpp"

using namespace chimera;

TEST(EstimateJointType, OneAxisIsAHingeAboutIt) {
  const Eigen::Vector3d axis = Eigen::Vector3d(1, 2, 0.5).normalized();
  std::vector<Eigen::Matrix3d> r;
  for (double t : {-0.4, 0.1, 0.5, 0.9}) r.push_back(Eigen::AngleAxisd(t, axis).toRotationMatrix());
  const auto m = estimate_joint_type(r);
  EXPECT_EQ(m.type, JointType::Hinge);
  EXPECT_NEAR(std::abs(m.axis.dot(axis)), 1.0, 1e-9);
  EXPECT_NEAR(m.max_angle, 0.9, 1e-9);
}

TEST(EstimateJointType, TwoAxesMakeABall) {
  std::vector<Eigen::Matrix3d> r;
  for (double t : {0.5, -0.5}) {
    r.push_back(Eigen::AngleAxisd(t, Eigen::Vector3d::UnitX()).toRotationMatrix());
    r.push_back(Eigen::AngleAxisd(t, Eigen::Vector3d::UnitZ()).toRotationMatrix());
  }
  EXPECT_EQ(estimate_joint_type(r).type, JointType::Ball);
  EXPECT_EQ(estimate_joint_type({}).type, JointType::Ball);
  EXPECT_EQ(parse_joint_type("hinge"), JointType::Hinge);
  EXPECT_FALSE(parse_joint_type("knee").has_value());
}
