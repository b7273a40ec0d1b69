// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/fabricate/settle_pose.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <limits>

#include "chimera/core/convex_polygon.hpp"
#include "chimera/fabricate/balance_poses.hpp"

namespace chimera {

Settled settle_pose(const MatrixX3d& points, const Eigen::Vector3d& com, const SettleOptions& o) {
  Settled s;
  MatrixX3d P = points;
  Eigen::Vector3d c = com;
  const Eigen::Vector3d up = Eigen::Vector3d::UnitY();
  for (int step = 0; step < o.max_steps; ++step) {
    const double y0 = P.col(1).minCoeff();
    std::vector<Eigen::Vector2d> contact;
    std::vector<int> ids;
    for (int i = 0; i < P.rows(); ++i)
      if (P(i, 1) - y0 <= o.contact_tolerance) {
        contact.emplace_back(P(i, 0), P(i, 2));
        ids.push_back(i);
      }
    const auto hull = convex_hull_2d(contact);
    // Three contacts spanning a real area with the centre of mass above them: it stands.
    double area = 0;
    for (size_t i = 1; i + 1 < hull.size(); ++i)
      area += 0.5 * ((hull[i] - hull[0]).x() * (hull[i + 1] - hull[0]).y() - (hull[i] - hull[0]).y() * (hull[i + 1] - hull[0]).x());
    const bool polygon = hull.size() >= 3 && area > o.contact_tolerance * o.contact_tolerance;
    const Eigen::Vector2d c2(c.x(), c.z());
    if (polygon && (o.until_polygon || signed_distance_to_convex_polygon(hull, c2) >= 0)) break;
    // Pivot: the edge the centre of mass is beyond, or the contact point, or the contact segment.
    Eigen::Vector2d pivot = hull.front(), axis2(0, 0);
    if (polygon) {
      double worst = std::numeric_limits<double>::infinity();
      for (size_t i = 0; i < hull.size(); ++i) {
        const Eigen::Vector2d a = hull[i], e = (hull[(i + 1) % hull.size()] - a).normalized();
        const double side = e.x() * (c2 - a).y() - e.y() * (c2 - a).x();  // < 0: outside this edge
        if (side < worst) {
          worst = side;
          pivot = a;
          axis2 = e;
        }
      }
    } else if (hull.size() >= 2) {
      // The farthest pair of contacts approximates the segment.
      double best = -1;
      for (size_t i = 0; i < hull.size(); ++i)
        for (size_t j = i + 1; j < hull.size(); ++j)
          if ((hull[i] - hull[j]).norm() > best) {
            best = (hull[i] - hull[j]).norm();
            pivot = hull[i];
            axis2 = (hull[j] - hull[i]).normalized();
          }
    }
    Eigen::Vector2d u2 = c2 - pivot;
    if (axis2.squaredNorm() > 0) u2 -= u2.dot(axis2) * axis2;
    if (u2.norm() < 1e-9) break;  // balanced on the pivot itself: nothing tips it
    u2.normalize();
    const Eigen::Vector3d u(u2.x(), 0, u2.y());
    const Eigen::Vector3d p(pivot.x(), y0, pivot.y());
    // Smallest tilt bringing a point down: height y cos t - h sin t = 0 at tan t = y / h.
    double theta = std::numeric_limits<double>::infinity();
    for (int i = 0; i < P.rows(); ++i) {
      const Eigen::Vector3d q = P.row(i).transpose() - p;
      const double h = q.dot(u), y = q.y();
      if (h <= 1e-9 || y <= o.contact_tolerance) continue;
      theta = std::min(theta, std::atan2(y, h));
    }
    if (!std::isfinite(theta)) break;
    // A figure standing on a polygon that would have to tip this far is falling over, not
    // settling: leave it on its designed stance for the carving to balance.
    if (polygon && s.tilt_deg + theta * 180 / M_PI > o.max_tilt_deg) break;
    s.tilt_deg += theta * 180 / M_PI;
    const Eigen::Vector3d axis = u.cross(up).normalized();  // turns +u downwards... sign checked below
    Eigen::Matrix3d R = Eigen::AngleAxisd(theta, axis).toRotationMatrix();
    if ((R * u).y() > 0) R = Eigen::AngleAxisd(-theta, axis).toRotationMatrix();
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    T.topLeftCorner<3, 3>() = R;
    T.topRightCorner<3, 1>() = p - R * p;
    P = ((P.rowwise() - p.transpose()) * R.transpose()).rowwise() + p.transpose();
    c = R * (c - p) + p;
    s.transform = T * s.transform;
  }
  s.ok = s.tilt_deg <= o.max_tilt_deg;
  return s;
}

}  // namespace chimera
