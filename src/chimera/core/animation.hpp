// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Animation clips: per-joint translation, rotation and scale keys, sampled at any time t.
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "chimera/core/transform.hpp"

namespace chimera {

struct Skeleton;

enum class Interpolation { Step, Linear, CubicSpline };

// Keys of one property. For CubicSpline, values holds 3 entries per key (in-tangent, value,
// out-tangent) as in glTF; otherwise one per key. times are strictly increasing.
template <class T>
struct Track {
  Interpolation interpolation = Interpolation::Linear;
  std::vector<double> times;
  std::vector<T> values;
  bool empty() const { return times.empty(); }
};

struct JointAnimation {
  int joint = -1;
  Track<Eigen::Vector3d> translation;
  Track<Eigen::Quaterniond> rotation;
  Track<Eigen::Vector3d> scale;
};

struct Clip {
  std::string name;
  std::vector<JointAnimation> channels;  // at most one per joint
  double duration() const;               // last key time over all tracks (0 for a static clip)
  int num_keys() const;                  // keys over all tracks
};

Eigen::Vector3d sample(const Track<Eigen::Vector3d>& track, double t, const Eigen::Vector3d& fallback);
Eigen::Quaterniond sample(const Track<Eigen::Quaterniond>& track, double t,
                          const Eigen::Quaterniond& fallback);
// Local transforms of every joint at time t (clamped to [0, duration]); joints without channels
// keep their rest transform.
std::vector<Trs> sample_clip(const Skeleton& s, const Clip& clip, double t);
// Empty string if times are finite and increasing, values finite and joints in range.
std::string validate_clip(const Clip& c, int num_joints);

}  // namespace chimera
