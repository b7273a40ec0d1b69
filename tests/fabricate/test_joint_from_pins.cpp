// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "chimera/fabricate/joint_from_pins.hpp"

using namespace chimera;

namespace {
const Eigen::Vector3d kCentre(1, 2, 3);
Eigen::Vector3d turn(const Eigen::Vector3d& v, const Eigen::Vector3d& axis, double deg) {
  return Eigen::AngleAxisd(deg * M_PI / 180, axis.normalized()) * v;
}
double deg(double rad) { return rad * 180 / M_PI; }
}  // namespace

// A knee: the shin leaves the thigh downwards and the pins swing it backwards in the y-z plane.
TEST(JointFromPins, PinsInOnePlaneMakeAHingeAboutItsNormal) {
  const Eigen::Vector3d bone(0, -1, 0), axis = Eigen::Vector3d::UnitX();
  const auto m = joint_from_pins(kCentre, bone, {turn(bone, axis, 30), turn(bone, axis, 110), turn(bone, axis, -10)});
  ASSERT_TRUE(m) << m.error().what();
  EXPECT_EQ(m->type, JointType::Hinge);
  EXPECT_TRUE(m->user_set);
  EXPECT_NEAR(std::abs(m->axis.dot(axis)), 1.0, 1e-9);
  ASSERT_EQ(m->limits.size(), 1u);
  EXPECT_NEAR(std::abs(m->limits[0].axis.dot(axis)), 1.0, 1e-9);
  // The axis is oriented so the larger swing is positive: +110 and -10 about +x.
  EXPECT_NEAR(m->axis.dot(axis), 1.0, 1e-9);
  EXPECT_NEAR(deg(m->limits[0].min_angle), -10, 1e-6);
  EXPECT_NEAR(deg(m->limits[0].max_angle), 110, 1e-6);
  EXPECT_NEAR(deg(m->max_angle), 110, 1e-6);
}

TEST(JointFromPins, HingeLimitsFollowTheAxisOrientation) {
  // The same swings about -x: the axis flips to keep the larger swing positive.
  const Eigen::Vector3d bone = Eigen::Vector3d(0, 1, 1).normalized(), axis = Eigen::Vector3d(1, 0, 0);
  const auto m = joint_from_pins(kCentre, bone * 3, {turn(bone, axis, -80), turn(bone, axis, 20)});
  ASSERT_TRUE(m);
  EXPECT_EQ(m->type, JointType::Hinge);
  EXPECT_NEAR(m->axis.dot(-axis), 1.0, 1e-9);
  EXPECT_NEAR(deg(m->limits[0].min_angle), -20, 1e-6);
  EXPECT_NEAR(deg(m->limits[0].max_angle), 80, 1e-6);
  // Turning the bone about the axis by each limit gives back the pins' directions.
  EXPECT_NEAR((turn(bone, m->axis, deg(m->limits[0].max_angle)) - turn(bone, axis, -80)).norm(), 0, 1e-9);
}

TEST(JointFromPins, SmallOutOfPlaneErrorIsStillAHinge) {
  const Eigen::Vector3d bone(0, 0, 1), axis(0, 1, 0);
  // 5 degrees out of the x-z plane: within the 10-degree tolerance.
  const Eigen::Vector3d p1 = turn(turn(bone, axis, 60), Eigen::Vector3d::UnitX(), 5);
  const auto m = joint_from_pins(kCentre, bone, {p1, turn(bone, axis, -30)});
  ASSERT_TRUE(m);
  EXPECT_EQ(m->type, JointType::Hinge);
  EXPECT_GT(std::abs(m->axis.dot(axis)), std::cos(6 * M_PI / 180));
  EXPECT_NEAR(std::abs(m->axis.dot(bone)), 0, 1e-9);  // the axis crosses the bone
}

TEST(JointFromPins, PinsAroundTheBoneMakeABallCone) {
  // A shoulder: pins to the front, the side and the back of the bone, 40-70 degrees out.
  const Eigen::Vector3d bone(1, 0, 0);
  const auto m = joint_from_pins(kCentre, bone,
                                 {turn(bone, Eigen::Vector3d::UnitY(), 40), turn(bone, Eigen::Vector3d::UnitZ(), 70),
                                  turn(bone, Eigen::Vector3d::UnitY(), -55)});
  ASSERT_TRUE(m);
  EXPECT_EQ(m->type, JointType::Ball);
  ASSERT_EQ(m->limits.size(), 1u);
  EXPECT_NEAR(m->limits[0].axis.dot(bone), 1.0, 1e-9);
  EXPECT_NEAR(deg(m->limits[0].max_angle), 70, 1e-6);
  EXPECT_NEAR(m->limits[0].min_angle, 0, 1e-12);
}

TEST(JointFromPins, OutOfPlaneBeyondToleranceIsABall) {
  // Two pins swing the part in the x-z plane, a third 20 degrees sideways out of it.
  const Eigen::Vector3d bone(0, 0, 1), axis(0, 1, 0);
  const std::vector<Eigen::Vector3d> pins = {turn(bone, axis, 60), turn(bone, axis, -30),
                                             turn(bone, Eigen::Vector3d::UnitX(), 20)};
  const auto ball = joint_from_pins(kCentre, bone, pins);
  ASSERT_TRUE(ball);
  EXPECT_EQ(ball->type, JointType::Ball);
  EXPECT_NEAR(deg(ball->limits[0].max_angle), 60, 1e-6);
  // A tolerance of 25 degrees takes it back to a hinge.
  EXPECT_EQ(joint_from_pins(kCentre, bone, pins, {25.0})->type, JointType::Hinge);
  // The plane is fitted through the bone, not fixed: the same pins turned about the bone stay a ball,
  // and the two in-plane pins turned together about the bone stay a hinge about the turned axis.
  const Eigen::Vector3d t = Eigen::AngleAxisd(0.7, bone) * axis;
  const auto hinge = joint_from_pins(kCentre, bone, {turn(bone, t, 60), turn(bone, t, -30)});
  ASSERT_TRUE(hinge);
  EXPECT_EQ(hinge->type, JointType::Hinge);
  EXPECT_NEAR(std::abs(hinge->axis.dot(t)), 1.0, 1e-9);
}

TEST(JointFromPins, OnePinIsAlwaysAHinge) {
  // Bone and one pin span a plane: the hinge turns the part from rest to the pin.
  const Eigen::Vector3d bone(0, -1, 0), pin = Eigen::Vector3d(0.3, -0.2, 0.9).normalized();
  const auto m = joint_from_pins(kCentre, bone, {pin * 7});
  ASSERT_TRUE(m);
  EXPECT_EQ(m->type, JointType::Hinge);
  EXPECT_NEAR(m->axis.dot(bone.cross(pin).normalized()), 1.0, 1e-9);
  EXPECT_NEAR(m->limits[0].max_angle, std::acos(bone.dot(pin)), 1e-9);
  EXPECT_NEAR(m->limits[0].min_angle, 0, 1e-12);
}

TEST(JointFromPins, BadPinsAreBadInput) {
  const Eigen::Vector3d bone(0, 1, 0);
  EXPECT_FALSE(joint_from_pins(kCentre, bone, {}));
  EXPECT_FALSE(joint_from_pins(kCentre, bone, {Eigen::Vector3d::Zero()}));
  EXPECT_FALSE(joint_from_pins(kCentre, bone, {Eigen::Vector3d(NAN, 0, 1)}));
  EXPECT_FALSE(joint_from_pins(kCentre, Eigen::Vector3d::Zero(), {Eigen::Vector3d::UnitX()}));
  EXPECT_EQ(joint_from_pins(kCentre, bone, {}).error().kind, ErrorKind::BadInput);
}
