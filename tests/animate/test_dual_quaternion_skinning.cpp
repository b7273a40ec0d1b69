// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "chimera/animate/dual_quaternion_skinning.hpp"
#include "chimera/core/model.hpp"
#include "chimera/core/skinning.hpp"

using namespace chimera;

namespace {

// A cylinder of rings along +X (radius r, x in [0, 2]) on two joints at x = 0 and x = 1, the
// weights blending linearly over x in [0.6, 1.4]: the classic twist test.
RiggedModel twist_cylinder(double r = 0.2, int rings = 41, int around = 32) {
  RiggedModel m;
  m.mesh.V.resize(rings * around, 3);
  std::vector<Eigen::Triplet<double>> trip;
  for (int i = 0; i < rings; ++i)
    for (int k = 0; k < around; ++k) {
      const double x = 2.0 * i / (rings - 1), a = 2 * M_PI * k / around;
      const int v = i * around + k;
      m.mesh.V.row(v) << x, r * std::cos(a), r * std::sin(a);
      const double w1 = std::clamp((x - 0.6) / 0.8, 0.0, 1.0);
      if (w1 < 1) trip.emplace_back(v, 0, 1 - w1);
      if (w1 > 0) trip.emplace_back(v, 1, w1);
    }
  std::vector<Eigen::Vector3i> faces;
  for (int i = 0; i + 1 < rings; ++i)
    for (int k = 0; k < around; ++k) {
      const int a = i * around + k, b = i * around + (k + 1) % around, c = a + around, d = b + around;
      faces.push_back({a, c, b});
      faces.push_back({b, c, d});
    }
  m.mesh.F.resize(static_cast<int>(faces.size()), 3);
  for (size_t f = 0; f < faces.size(); ++f) m.mesh.F.row(static_cast<int>(f)) = faces[f].transpose();
  Joint j0, j1;
  j0.name = "a";
  j1.name = "b";
  j1.parent = 0;
  j1.rest.t = Eigen::Vector3d(1, 0, 0);
  m.skeleton.joints = {j0, j1};
  rebind_to_rest(m.skeleton);
  m.weights = SkinWeights(m.mesh.num_vertices(), 2);
  m.weights.setFromTriplets(trip.begin(), trip.end());
  return m;
}

// Mean distance from the x axis of the ring at x = 1 (the middle of the blend).
double middle_radius(const MatrixX3d& V, int rings = 41, int around = 32) {
  const int i = (rings - 1) / 2;
  double s = 0;
  for (int k = 0; k < around; ++k) s += V.row(i * around + k).tail<2>().norm();
  return s / around;
}

TEST(DualQuaternionSkinning, TwistKeepsTheCrossSectionWhereLinearBlendCollapses) {
  const RiggedModel m = twist_cylinder();
  std::vector<Trs> pose = rest_pose(m.skeleton);
  pose[1].r = Eigen::Quaterniond(Eigen::AngleAxisd(150.0 * M_PI / 180.0, Eigen::Vector3d::UnitX()));
  const MatrixX3d lbs = pose_vertices(m, pose, SkinningMethod::Linear);
  const MatrixX3d dqs = pose_vertices(m, pose, SkinningMethod::DualQuaternion);
  const double r_lbs = middle_radius(lbs), r_dqs = middle_radius(dqs);
  // LBS at 50/50 between 0 and 150 degrees: cos(75 deg) = 0.26 of the radius.
  EXPECT_LT(r_lbs, 0.35 * 0.2);
  EXPECT_NEAR(r_dqs, 0.2, 0.01 * 0.2);
  // The twisted joint's own vertices (weight 1 on b) are where both methods put them.
  for (int v = 0; v < m.mesh.num_vertices(); ++v)
    if (m.mesh.V(v, 0) > 1.45 || m.mesh.V(v, 0) < 0.55) ASSERT_LT((lbs.row(v) - dqs.row(v)).norm(), 1e-9) << v;
}

TEST(DualQuaternionSkinning, EnclosedVolumeIsKeptUnderTwist) {
  RiggedModel m = twist_cylinder();
  auto volume = [&](const MatrixX3d& V) {
    // Open tube: volume of the closed solid between the end caps via the divergence theorem on the
    // side wall plus the two planar caps (x = 0 and x = 2 rings stay planar and centred).
    double vol = 0;
    for (int f = 0; f < m.mesh.num_faces(); ++f) {
      const Eigen::Vector3d a = V.row(m.mesh.F(f, 0)), b = V.row(m.mesh.F(f, 1)), c = V.row(m.mesh.F(f, 2));
      vol += a.dot(b.cross(c)) / 6.0;
    }
    return std::abs(vol);
  };
  const double v0 = volume(m.mesh.V);
  std::vector<Trs> pose = rest_pose(m.skeleton);
  pose[1].r = Eigen::Quaterniond(Eigen::AngleAxisd(120.0 * M_PI / 180.0, Eigen::Vector3d::UnitX()));
  const double v_lbs = volume(pose_vertices(m, pose, SkinningMethod::Linear));
  const double v_dqs = volume(pose_vertices(m, pose, SkinningMethod::DualQuaternion));
  EXPECT_LT(v_lbs, 0.85 * v0);
  EXPECT_NEAR(v_dqs, v0, 0.03 * v0);
}

TEST(DualQuaternionSkinning, MatchesLinearBlendForRigidMotionAndHandlesAntipodes) {
  const RiggedModel m = twist_cylinder();
  std::vector<Trs> pose = rest_pose(m.skeleton);
  pose[0].t = Eigen::Vector3d(0.3, -1, 2);
  pose[0].r = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  const MatrixX3d lbs = pose_vertices(m, pose, SkinningMethod::Linear);
  const MatrixX3d dqs = pose_vertices(m, pose, SkinningMethod::DualQuaternion);
  EXPECT_LT((lbs - dqs).cwiseAbs().maxCoeff(), 1e-9);
  // The same rotation written as -q must give the same result.
  std::vector<Eigen::Matrix4d> S = skinning_matrices(m.skeleton, pose);
  pose[1].r.coeffs() *= -1;
  const MatrixX3d again = dual_quaternion_skinning(m.mesh.V, m.weights, skinning_matrices(m.skeleton, pose));
  EXPECT_LT((again - dual_quaternion_skinning(m.mesh.V, m.weights, S)).cwiseAbs().maxCoeff(), 1e-9);
}

}  // namespace
