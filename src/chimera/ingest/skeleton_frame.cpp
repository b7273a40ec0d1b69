// SPDX-License-Identifier: GPL-3.0-or-later
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <limits>
#include <cmath>
#include <map>
#include <vector>

#include "chimera/core/similarity.hpp"
#include "chimera/ingest/label_joints.hpp"
#include "chimera/ingest/normalize_frame.hpp"

namespace chimera {

namespace {

using Eigen::Vector3d;

// The model axis v is within max_deg of, or v itself.
Vector3d snap_to_axis(const Vector3d& v, double max_deg, bool* snapped) {
  int k;
  v.cwiseAbs().maxCoeff(&k);
  Vector3d a = Vector3d::Zero();
  a[k] = v[k] > 0 ? 1.0 : -1.0;
  if (std::acos(std::min(1.0, std::abs(v.dot(a)))) * 180.0 / M_PI <= max_deg) {
    *snapped = true;
    return a;
  }
  return v;
}

// Up refined by the sole plane: the lowest vertices along up (those on a leg), when they spread
// in two directions, give the floor's normal; kept when within sole_max_tilt_deg of the legs' up
// and orthogonal to left. Twice, the second from the first's answer. True when up was changed.
bool sole_plane_up(const MatrixX3d& V, const std::vector<char>& on_leg, const Vector3d& legs_up, const Vector3d& left,
                   const FrameOptions& o, Vector3d& up) {
  bool found = false;
  for (int iter = 0; iter < 2 && V.rows() >= 3; ++iter) {
    const Eigen::VectorXd h = V * up;
    const double lo = h.minCoeff(), height = h.maxCoeff() - lo;
    std::vector<Vector3d> pts;
    for (int v = 0; v < V.rows(); ++v)
      if (h[v] <= lo + o.sole_band * height && on_leg[v]) pts.push_back(V.row(v).transpose());
    if (pts.size() < 3) break;
    Vector3d c = Vector3d::Zero();
    for (const auto& p : pts) c += p;
    c /= pts.size();
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    for (const auto& p : pts) C += (p - c) * (p - c).transpose();
    C /= pts.size();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
    if (std::sqrt(std::max(0.0, es.eigenvalues()[1])) < o.sole_min_spread * height) break;
    Vector3d n = es.eigenvectors().col(0);
    if (n.dot(legs_up) < 0) n = -n;
    n -= n.dot(left) * left;
    if (n.norm() < 1e-9) break;
    n.normalize();
    if (n.dot(legs_up) < std::cos(o.sole_max_tilt_deg * M_PI / 180.0)) break;
    up = n;
    found = true;
  }
  return found;
}

}  // namespace

Result<FrameReport> skeleton_frame(const RiggedModel& m, const FrameOptions& o) {
  const Skeleton& s = m.skeleton;
  if (s.empty()) return bad_input(m.meta.source_file, "skeleton_frame needs a rigged model");
  const auto G = rest_global_transforms(s);
  std::vector<Vector3d> P;
  for (const auto& g : G) P.push_back(g.block<3, 1>(0, 3));
  if (!P.empty() && !std::all_of(P.begin(), P.end(), [](const Vector3d& p) { return p.allFinite(); }))
    return bad_input(m.meta.source_file, "skeleton has non-finite joint positions");

  // Left: per sided family, mean(.L) - mean(.R).
  std::map<std::string, std::pair<Vector3d, int>> sums[2];
  for (int j = 0; j < s.size(); ++j) {
    const char side = label_side(s.joints[j].label);
    if (!side) continue;
    auto& e = sums[side == 'L' ? 0 : 1][label_part(s.joints[j].label)];
    if (e.second == 0) e.first.setZero();
    e.first += P[j];
    ++e.second;
  }
  Vector3d left = Vector3d::Zero();
  for (const auto& [fam, l] : sums[0])
    if (auto it = sums[1].find(fam); it != sums[1].end())
      left += l.first / l.second - it->second.first / it->second.second;

  // Up: along each leg, from its foot to its top joint. The foot is the chain's far end, or the
  // joint before it when the last bone turns forward (a toe: ankle to toe is level, not upright).
  std::vector<Vector3d> legs;
  std::vector<char> is_leg_joint(s.size(), 0);
  for (int j = 0; j < s.size(); ++j) {
    const std::string part = label_part(s.joints[j].label);
    if (part != "leg" && part != "foreleg" && part != "hindleg") continue;
    is_leg_joint[j] = 1;
    const int p = s.joints[j].parent;
    if (p >= 0 && s.joints[p].label == s.joints[j].label) continue;  // not a chain root
    int end = j;
    for (int k = j + 1; k < s.size(); ++k) {
      bool inside = false;  // k descends from j within the chain
      for (int a = k; a >= 0 && !inside; a = s.joints[a].parent) {
        if (s.joints[a].label != s.joints[j].label) break;
        inside = a == j;
      }
      if (inside && (P[k] - P[j]).norm() > (P[end] - P[j]).norm()) end = k;
    }
    if (end == j) continue;
    int foot = end;
    const int before = s.joints[end].parent;
    if (before != j && before >= 0) {
      const Vector3d last = P[end] - P[before], whole = P[end] - P[j];
      if (last.norm() > 0 && last.normalized().dot(whole.normalized()) < std::cos(M_PI / 4)) foot = before;
    }
    if ((P[j] - P[foot]).norm() > 0) legs.push_back((P[j] - P[foot]).normalized());
  }
  Vector3d up = Vector3d::Zero();
  for (const auto& l : legs) up += l;
  double up_weight = 1.0;
  if (up.norm() < 1e-9) {
    // No legs (a snake, a bust): the head above the torso, less trusted.
    Vector3d head = Vector3d::Zero(), torso = Vector3d::Zero();
    int nh = 0, nt = 0;
    for (int j = 0; j < s.size(); ++j) {
      if (s.joints[j].label == "head") head += P[j], ++nh;
      if (s.joints[j].label == "torso") torso += P[j], ++nt;
    }
    if (nh && nt) up = head / nh - torso / nt, up_weight = 0.5;
  }
  if (left.norm() < 1e-12) return bad_input(m.meta.source_file, "no labelled left/right joints to orient the character");
  if (up.norm() < 1e-12) return bad_input(m.meta.source_file, "no labelled legs or head above a torso to tell up");
  left.normalize();
  up -= up.dot(left) * left;
  if (up.norm() < 1e-9) return bad_input(m.meta.source_file, "the legs run along the left/right axis");
  up.normalize();
  const Vector3d legs_up = up;

  FrameReport f;
  f.method = "skeleton";
  const MatrixX3d& V = m.mesh.V;
  // Sole plane: the lowest vertices along up, when they spread in two directions. Only vertices
  // skinned mostly to a leg count when there are weights: a tail dragging on the floor is no sole.
  std::vector<char> on_leg(V.rows(), 1);
  if (m.weights.rows() == V.rows() && m.weights.cols() == s.size() && !legs.empty())
    for (int v = 0; v < V.rows(); ++v) {
      int best = -1;
      double bw = 0;
      for (SkinWeights::InnerIterator it(m.weights, v); it; ++it)
        if (it.value() > bw) bw = it.value(), best = static_cast<int>(it.col());
      on_leg[v] = best >= 0 && is_leg_joint[best];
    }
  if (sole_plane_up(V, on_leg, legs_up, left, o, up)) f.sole_plane = true;
  if (o.snap_degrees > 0) {
    bool snapped = false;
    const Vector3d su = snap_to_axis(up, o.snap_degrees, &snapped);
    Vector3d sl = left - left.dot(su) * su;
    sl.normalize();
    sl = snap_to_axis(sl, o.snap_degrees, &snapped);
    if (snapped && std::abs(su.dot(sl)) < 1e-9) {
      up = su;
      left = sl;
      f.snapped = true;
    }
  }
  const Vector3d raw_left = left;
  left -= left.dot(up) * up;
  f.left_confidence = left.norm() / std::max(1e-12, raw_left.norm());
  left.normalize();
  const Vector3d fwd = left.cross(up);
  f.rotation.row(0) = left.transpose();
  f.rotation.row(1) = up.transpose();
  f.rotation.row(2) = fwd.transpose();
  double cos_sum = 0;
  for (const auto& l : legs) cos_sum += std::max(0.0, l.dot(up));
  f.up_confidence = legs.empty() ? up_weight * 0.5 : cos_sum / legs.size();

  // Bounding box in the rotated frame: of the mesh, or of the joints when there is none.
  Vector3d lo = Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  if (V.rows() > 0) {
    for (int v = 0; v < V.rows(); ++v) {
      const Vector3d q = f.rotation * V.row(v).transpose();
      lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
    }
  } else {
    for (const auto& p : P) {
      const Vector3d q = f.rotation * p;
      lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
    }
  }
  f.source_height = hi.y() - lo.y();
  if (!(f.source_height > 0)) return bad_input(m.meta.source_file, "the character has no height");
  f.scale = o.target_height > 0 ? o.target_height / f.source_height : 1.0;
  f.translation = -f.scale * Vector3d(0.5 * (lo.x() + hi.x()), lo.y(), 0.5 * (lo.z() + hi.z()));
  return f;
}

Status apply_frame(RiggedModel& m, const FrameReport& f) {
  if (!(f.scale > 0) || !std::isfinite(f.scale)) return bad_input(m.meta.source_file, "frame scale must be positive");
  if (!f.rotation.allFinite() || !f.translation.allFinite() ||
      (f.rotation * f.rotation.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6 || f.rotation.determinant() < 0)
    return bad_input(m.meta.source_file, "frame rotation is not a rotation");
  transform_model(m, f.scale, f.rotation, f.translation);
  m.meta.unit_scale *= f.scale;
  return {};
}

}  // namespace chimera
