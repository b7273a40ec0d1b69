// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Sampled poses to a clip and back, and the world-space edit every procedural motion makes.
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "chimera/core/animation.hpp"
#include "chimera/core/skeleton.hpp"

namespace chimera {

// A linear clip with one key per pose (#times poses of #J local transforms each). Only joints whose
// transform differs from rest somewhere get channels, and only the properties that change;
// consecutive rotation keys are kept in one hemisphere so that interpolation takes the short way.
Clip clip_from_poses(const Skeleton& s, const std::string& name, const std::vector<double>& times,
                     const std::vector<std::vector<Trs>>& poses);

// Turns joint j by `delta`, a rotation about its own position given in model space: its local
// rotation becomes P^-1 delta P r, with P the rotation of the parent's global transform G[parent].
void rotate_in_model_space(const Skeleton& s, const std::vector<Eigen::Matrix4d>& G, int j,
                           const Eigen::Quaterniond& delta, std::vector<Trs>& local);

// The rotation part of a global transform (scale removed).
Eigen::Quaterniond rotation_of(const Eigen::Matrix4d& G);

// Frame times 0, 1/fps, ..., duration (the last one exactly duration); at least two.
std::vector<double> frame_times(double duration, double fps);

}  // namespace chimera
