// SPDX-License-Identifier: GPL-3.0-or-later
// nearest_rotation against known polar factors and a brute-force search over rotations;
// mass_properties against solids whose volume and centroid are known in closed form.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "chimera/core/mass_properties.hpp"
#include "chimera/core/nearest_rotation.hpp"

#include "../shared/unit_cube.hpp"

using namespace chimera;
using Eigen::Matrix3d;
using Eigen::Vector3d;

TEST(NearestRotation, PolarFactorOfRotationTimesStretch) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1, 1), s(0.2, 3.0);
  for (int trial = 0; trial < 200; ++trial) {
    const Matrix3d Q = Eigen::Quaterniond(Eigen::Vector4d(u(rng), u(rng), u(rng), u(rng)).normalized()).toRotationMatrix();
    const Matrix3d B = Eigen::Quaterniond(Eigen::Vector4d(u(rng), u(rng), u(rng), u(rng)).normalized()).toRotationMatrix();
    const Matrix3d S = B * Vector3d(s(rng), s(rng), s(rng)).asDiagonal() * B.transpose();  // symmetric positive definite
    EXPECT_LT((nearest_rotation(Q * S) - Q).norm(), 1e-9);
  }
}

TEST(NearestRotation, NoMatrixOnASampleOfRotationsIsCloser) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  auto random_rotation = [&] {
    return Eigen::Quaterniond(Eigen::Vector4d(u(rng), u(rng), u(rng), u(rng)).normalized()).toRotationMatrix();
  };
  for (int trial = 0; trial < 50; ++trial) {
    Matrix3d A;
    for (int i = 0; i < 9; ++i) A(i / 3, i % 3) = u(rng);  // any matrix, reflections included
    const Matrix3d R = nearest_rotation(A);
    EXPECT_LT((R.transpose() * R - Matrix3d::Identity()).norm(), 1e-12);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
    const double best = (A - R).norm();
    for (int k = 0; k < 2000; ++k) EXPECT_GE((A - random_rotation()).norm(), best - 1e-12);
  }
  const Matrix3d mirror = Vector3d(1, 1, -1).asDiagonal();
  EXPECT_NEAR(nearest_rotation(mirror).determinant(), 1.0, 1e-12);
}


TEST(MassProperties, BoxFarFromTheOrigin) {
  MatrixX3d V = test_shapes::unit_cube().V;
  const MatrixX3i F = test_shapes::unit_cube().F;
  V.col(0) *= 2.0;
  V.col(2) *= 3.0;
  V.rowwise() += Eigen::RowVector3d(1e3, -2e3, 3e3);
  const MassProperties m = mass_properties(V, F);
  EXPECT_NEAR(m.volume, 6.0, 1e-6);  // summed at the origin: rounding of terms of 1e10
  EXPECT_NEAR((m.centroid - Vector3d(1e3 + 1, -2e3 + 0.5, 3e3 + 1.5)).norm(), 0, 1e-9);
  EXPECT_EQ(signed_volume(V, F), m.volume);
  EXPECT_EQ(volume_centroid(V, F), m.centroid);
  MatrixX3i R = F;
  R.col(1).swap(R.col(2));
  EXPECT_NEAR(signed_volume(V, R), -6.0, 1e-6);
  EXPECT_NEAR((volume_centroid(V, R) - m.centroid).norm(), 0, 1e-9);
}

TEST(MassProperties, TetrahedronAndEmpty) {
  MatrixX3d V(4, 3);
  V << 1, 2, 3, 3, 2, 3, 1, 5, 3, 1, 2, 7;  // legs 2, 3, 4 along +x, +y, +z from (1,2,3)
  MatrixX3i F(4, 3);
  F << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  const MassProperties m = mass_properties(V, F);
  EXPECT_NEAR(m.volume, 2.0 * 3.0 * 4.0 / 6.0, 1e-12);
  EXPECT_NEAR((m.centroid - Vector3d(1.5, 2.75, 4.0)).norm(), 0, 1e-12);  // mean of the corners
  const MassProperties e = mass_properties(MatrixX3d(0, 3), MatrixX3i(0, 3));
  EXPECT_EQ(e.volume, 0.0);
  EXPECT_EQ(e.centroid, Vector3d::Zero());
}
