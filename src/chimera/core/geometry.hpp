// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Basic measures of triangle meshes.
#include <Eigen/Core>

#include "chimera/core/mass_properties.hpp"  // signed_volume, volume_centroid
#include "chimera/core/mesh.hpp"

namespace chimera {

struct Box {
  Eigen::Vector3d min = Eigen::Vector3d::Constant(0.0);
  Eigen::Vector3d max = Eigen::Vector3d::Constant(0.0);
  Eigen::Vector3d size() const { return max - min; }
  double diagonal() const { return size().norm(); }
};

Box bounding_box(const MatrixX3d& V);
MatrixX3d face_normals(const MatrixX3d& V, const MatrixX3i& F);  // #F by 3, unit (zero if degenerate)
MatrixX3d vertex_normals(const MatrixX3d& V, const MatrixX3i& F); // #V by 3, area weighted
double surface_area(const MatrixX3d& V, const MatrixX3i& F);

// Axis (0, 1 or 2) and sign (+1/-1) that most likely point up, and a confidence in [0,1].
struct UpAxisGuess {
  int axis = 1;
  int sign = 1;
  double confidence = 0.0;
  const char* name() const;  // "+Y", "-Z", ...
};
// Uses the skeleton when root/head joints are given (from root towards head is up); otherwise the
// mesh: the longest bounding-box extent for tall shapes, else the axis whose low side carries the
// largest flat (downward-facing) contact area.
UpAxisGuess guess_up_axis(const MatrixX3d& V, const MatrixX3i& F);

}  // namespace chimera
