// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/fabricate/joint_geometry.hpp"

#include <Eigen/Geometry>
#include <cmath>

#include "chimera/fabricate/solid_boolean.hpp"
#include "chimera/fabricate/solid_primitives.hpp"

namespace chimera {

Eigen::Vector3d joint_centre(const JointSite& s, const JointGeometryOptions& o) {
  return s.point - o.socket_depth * s.radius * s.normal.normalized();
}

namespace {
Status apply(Mesh& target, const Mesh& tool, BooleanOp op) {
  auto r = solid_boolean(target, tool, op);
  if (!r) return r.error();
  target = std::move(*r);
  return {};
}
Status unite_all(Mesh& acc, const std::vector<Mesh>& parts) {
  for (const auto& p : parts)
    if (auto st = apply(acc, p, BooleanOp::Union); !st) return st;
  return {};
}
}  // namespace

Status joint_geometry(Mesh& parent, Mesh& child, const JointSite& site, const JointGeometryOptions& o) {
  const Eigen::Vector3d n = site.normal.normalized();
  const double R = site.radius, d = o.clearance;
  const Eigen::Vector3d b = joint_centre(site, o);
  const Eigen::Vector3d neck_end = site.point + (site.gap + R) * n;
  const double rn = o.neck_ratio * R;
  Mesh tool, cavity;
  if (site.type == JointType::Ball) {
    tool = sphere_solid(b, R, o.sphere_subdivisions, Fit::Inscribed);
    cavity = sphere_solid(b, R + d, o.sphere_subdivisions, Fit::Circumscribed);
    const Eigen::Vector3d u = n.unitOrthogonal(), v = n.cross(u);
    std::vector<Mesh> bumps, dimples;
    for (int k = 0; k < o.bumps; ++k) {
      const double t = 2 * M_PI * k / o.bumps;
      const Eigen::Vector3d at = b + R * (std::cos(t) * u + std::sin(t) * v);
      // Centred on the ball's surface: half of each bump stands out, r_b high.
      bumps.push_back(sphere_solid(at, o.bump_radius, 1, Fit::Inscribed));
      dimples.push_back(sphere_solid(at, o.bump_radius + d, 1, Fit::Circumscribed));
    }
    if (auto st = unite_all(tool, bumps); !st) return st;
    if (auto st = unite_all(cavity, dimples); !st) return st;
    if (auto st = apply(tool, cylinder_solid(b, neck_end, rn, o.cylinder_sides, Fit::Inscribed), BooleanOp::Union); !st)
      return st;
  } else {
    const Eigen::Vector3d a = (site.axis - site.axis.dot(n) * n).normalized();
    const double L = 1.2 * R, rp = 0.35 * R, ext = 0.6 * R;
    tool = cylinder_solid(b - L / 2 * a, b + L / 2 * a, R, o.cylinder_sides, Fit::Inscribed);
    cavity = cylinder_solid(b - (L / 2 + d) * a, b + (L / 2 + d) * a, R + d, o.cylinder_sides, Fit::Circumscribed);
    const Mesh pin = cylinder_solid(b - (L / 2 + ext) * a, b + (L / 2 + ext) * a, rp, o.cylinder_sides / 2, Fit::Inscribed, 0.1);
    const Mesh hole =
        cylinder_solid(b - (L / 2 + ext + d) * a, b + (L / 2 + ext + d) * a, rp + d, o.cylinder_sides / 2, Fit::Circumscribed, 0.1);
    // The neck: a plate across the knuckle's length (a little short of its ends, which would
    // otherwise be coplanar with the plate's sides), thin enough to swing in the cavity's slot.
    Eigen::Matrix3d F;
    F.col(0) = a;
    F.col(2) = n;
    F.col(1) = n.cross(a);
    const Eigen::Vector3d mid = (b + neck_end) / 2;
    const Mesh neck = box_solid(mid, F, Eigen::Vector3d(0.45 * L, 0.45 * R, (neck_end - b).norm() / 2));
    if (auto st = unite_all(tool, {pin, neck}); !st) return st;
    if (auto st = apply(cavity, hole, BooleanOp::Union); !st) return st;
  }
  if (auto st = apply(parent, cavity, BooleanOp::Difference); !st) return st;
  if (auto st = apply(child, tool, BooleanOp::Union); !st) return st;
  return {};
}

}  // namespace chimera
