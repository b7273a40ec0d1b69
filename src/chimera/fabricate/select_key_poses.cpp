// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/fabricate/select_key_poses.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "chimera/core/convex_polygon.hpp"
#include "chimera/core/geometry.hpp"
#include "chimera/core/skinning.hpp"
#include "chimera/fabricate/balance_poses.hpp"
#include "chimera/fabricate/settle_pose.hpp"
#include "chimera/fabricate/solid_primitives.hpp"

namespace chimera {

std::vector<KeyPoseScore> score_key_poses(const RiggedModel& m, const Clip& c, const KeyPoseOptions& o) {
  std::vector<KeyPoseScore> out;
  if (!m.rigged() || m.mesh.num_faces() == 0) return out;
  const double T = c.duration();
  const Box box = bounding_box(m.mesh.V);
  const double tol = o.contact_fraction * std::max(box.size().y(), 1e-12);
  const int n = std::max(1, o.samples);
  for (int k = 0; k < n; ++k) {
    KeyPoseScore s;
    s.time = T * k / n;  // a cycle's last instant repeats its first
    const MatrixX3d P = pose_vertices(m, sample_clip(m.skeleton, c, s.time));
    const MassProperties mp = mass_properties(P, m.mesh.F);
    SettleOptions so;
    so.contact_tolerance = tol;
    const Settled st = settle_pose(P, mp.centroid, so);
    s.tilt_deg = st.tilt_deg;
    s.rests = st.ok;
    const Eigen::Matrix3d R = st.transform.topLeftCorner<3, 3>();
    const Eigen::Vector3d t = st.transform.topRightCorner<3, 1>();
    double ymin = std::numeric_limits<double>::infinity();
    MatrixX3d Q = (P * R.transpose()).rowwise() + t.transpose();
    for (int i = 0; i < Q.rows(); ++i) ymin = std::min(ymin, Q(i, 1));
    std::vector<Eigen::Vector2d> contact;
    for (int i = 0; i < Q.rows(); ++i)
      if (Q(i, 1) - ymin <= tol) contact.emplace_back(Q(i, 0), Q(i, 2));
    const Eigen::Vector3d com = R * mp.centroid + t;
    s.margin = signed_distance_to_convex_polygon(convex_hull_2d(contact), Eigen::Vector2d(com.x(), com.z()));
    out.push_back(s);
  }
  return out;
}

std::vector<double> select_key_poses(const std::vector<KeyPoseScore>& scores, double duration, int count,
                                     const KeyPoseOptions& o) {
  std::vector<double> chosen;
  if (scores.empty() || count < 1) return chosen;
  const double sep = count > 1 && duration > 0 ? o.min_separation * duration / count : 0.0;
  auto apart = [&](double t) {
    for (double c : chosen) {
      double d = std::abs(t - c);
      if (duration > 0) d = std::min(d, duration - d);
      if (d + 1e-9 < sep) return false;
    }
    return true;
  };
  std::vector<size_t> order(scores.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    if (scores[a].rests != scores[b].rests) return scores[a].rests;
    return scores[a].margin > scores[b].margin;
  });
  std::vector<bool> used(scores.size(), false);
  for (size_t i : order) {
    if (static_cast<int>(chosen.size()) == count) break;
    if (scores[i].rests && scores[i].margin > 0 && apart(scores[i].time)) {
      chosen.push_back(scores[i].time);
      used[i] = true;
    }
  }
  // Too few planted frames: the rest evenly over the clip, nearest unused instant each.
  for (int k = 0; static_cast<int>(chosen.size()) < count && k < count; ++k) {
    const double want = duration * k / count;
    size_t best = scores.size();
    double bd = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < scores.size(); ++i)
      if (!used[i] && std::abs(scores[i].time - want) < bd) {
        bd = std::abs(scores[i].time - want);
        best = i;
      }
    if (best == scores.size()) break;
    used[best] = true;
    chosen.push_back(scores[best].time);
  }
  std::sort(chosen.begin(), chosen.end());
  return chosen;
}

}  // namespace chimera
