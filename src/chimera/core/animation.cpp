// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/core/animation.hpp"

#include <algorithm>
#include <cmath>

#include "chimera/core/skeleton.hpp"

namespace chimera {

namespace {

// Key k with times[k] <= t < times[k+1], and the fraction u in [0,1) between them.
template <class T>
std::pair<int, double> locate(const Track<T>& tr, double t) {
  const auto& ts = tr.times;
  if (t <= ts.front()) return {0, 0.0};
  if (t >= ts.back()) return {static_cast<int>(ts.size()) - 1, 0.0};
  const int k = static_cast<int>(std::upper_bound(ts.begin(), ts.end(), t) - ts.begin()) - 1;
  const double dt = ts[k + 1] - ts[k];
  return {k, dt > 0 ? (t - ts[k]) / dt : 0.0};
}

// glTF Appendix C cubic Hermite spline between keys k and k+1.
template <class T>
T hermite(const Track<T>& tr, int k, double u) {
  const double dt = tr.times[k + 1] - tr.times[k];
  const T& p0 = tr.values[3 * k + 1];
  const T& m0 = tr.values[3 * k + 2];
  const T& p1 = tr.values[3 * (k + 1) + 1];
  const T& m1 = tr.values[3 * (k + 1)];
  const double u2 = u * u, u3 = u2 * u;
  return (2 * u3 - 3 * u2 + 1) * p0 + (u3 - 2 * u2 + u) * dt * m0 + (-2 * u3 + 3 * u2) * p1 +
         (u3 - u2) * dt * m1;
}

template <class T>
const T& key_value(const Track<T>& tr, int k) {
  return tr.interpolation == Interpolation::CubicSpline ? tr.values[3 * k + 1] : tr.values[k];
}

}  // namespace

Eigen::Vector3d sample(const Track<Eigen::Vector3d>& tr, double t, const Eigen::Vector3d& fallback) {
  if (tr.empty()) return fallback;
  const auto [k, u] = locate(tr, t);
  const bool last = k + 1 >= static_cast<int>(tr.times.size());
  if (last || u == 0.0 || tr.interpolation == Interpolation::Step) return key_value(tr, k);
  if (tr.interpolation == Interpolation::CubicSpline) return hermite(tr, k, u);
  return (1 - u) * key_value(tr, k) + u * key_value(tr, k + 1);
}

Eigen::Quaterniond sample(const Track<Eigen::Quaterniond>& tr, double t,
                          const Eigen::Quaterniond& fallback) {
  if (tr.empty()) return fallback;
  const auto [k, u] = locate(tr, t);
  const bool last = k + 1 >= static_cast<int>(tr.times.size());
  if (last || u == 0.0 || tr.interpolation == Interpolation::Step) return key_value(tr, k).normalized();
  if (tr.interpolation == Interpolation::CubicSpline) {
    const double dt = tr.times[k + 1] - tr.times[k];
    const Eigen::Vector4d p0 = tr.values[3 * k + 1].coeffs(), m0 = tr.values[3 * k + 2].coeffs();
    const Eigen::Vector4d p1 = tr.values[3 * (k + 1) + 1].coeffs(), m1 = tr.values[3 * (k + 1)].coeffs();
    const double u2 = u * u, u3 = u2 * u;
    const Eigen::Vector4d c = (2 * u3 - 3 * u2 + 1) * p0 + (u3 - 2 * u2 + u) * dt * m0 +
                              (-2 * u3 + 3 * u2) * p1 + (u3 - u2) * dt * m1;
    return Eigen::Quaterniond(c[3], c[0], c[1], c[2]).normalized();
  }
  // slerp takes the shorter arc, as glTF viewers do.
  return key_value(tr, k).normalized().slerp(u, key_value(tr, k + 1).normalized());
}

double Clip::duration() const {
  double d = 0;
  for (const auto& c : channels) {
    if (!c.translation.empty()) d = std::max(d, c.translation.times.back());
    if (!c.rotation.empty()) d = std::max(d, c.rotation.times.back());
    if (!c.scale.empty()) d = std::max(d, c.scale.times.back());
  }
  return d;
}

int Clip::num_keys() const {
  size_t n = 0;
  for (const auto& c : channels) n += c.translation.times.size() + c.rotation.times.size() + c.scale.times.size();
  return static_cast<int>(n);
}

std::vector<Trs> sample_clip(const Skeleton& s, const Clip& clip, double t) {
  std::vector<Trs> pose = rest_pose(s);
  t = std::clamp(t, 0.0, clip.duration());
  for (const auto& c : clip.channels) {
    if (c.joint < 0 || c.joint >= s.size()) continue;
    Trs& p = pose[c.joint];
    p.t = sample(c.translation, t, p.t);
    p.r = sample(c.rotation, t, p.r);
    p.s = sample(c.scale, t, p.s);
  }
  return pose;
}

namespace {
bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }
bool finite(const Eigen::Quaterniond& q) { return q.coeffs().allFinite(); }

template <class T>
std::string check_track(const Track<T>& tr, const char* what) {
  const size_t per = tr.interpolation == Interpolation::CubicSpline ? 3 : 1;
  if (tr.values.size() != per * tr.times.size()) return std::string(what) + " track has mismatched key and value counts";
  for (size_t i = 0; i < tr.times.size(); ++i) {
    if (!std::isfinite(tr.times[i]) || tr.times[i] < 0) return std::string(what) + " track has an invalid key time";
    if (i && !(tr.times[i] > tr.times[i - 1])) return std::string(what) + " track key times are not increasing";
  }
  for (const auto& v : tr.values)
    if (!finite(v)) return std::string(what) + " track has non-finite values";
  return "";
}
}  // namespace

std::string validate_clip(const Clip& c, int num_joints) {
  for (const auto& ch : c.channels) {
    if (ch.joint < 0 || ch.joint >= num_joints)
      return "clip '" + c.name + "' animates joint " + std::to_string(ch.joint) + " of " + std::to_string(num_joints);
    for (auto e : {check_track(ch.translation, "translation"), check_track(ch.rotation, "rotation"),
                   check_track(ch.scale, "scale")})
      if (!e.empty()) return "clip '" + c.name + "': " + e;
  }
  return "";
}

}  // namespace chimera
