// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Print-in-place mechanical joints between two pieces (paper section 5.3, Figure 8): a ball on the
// child in a socket of the parent, or a hinge (knuckle and pin), with one clearance everywhere
// between moving surfaces and friction bumps that hold a pose (Cali et al. 2012).
#include <Eigen/Core>

#include "chimera/core/mesh.hpp"
#include "chimera/core/status.hpp"
#include "chimera/fabricate/estimate_joint_type.hpp"

namespace chimera {

// Lengths in the pieces' units (mm at print scale). Defaults: docs/FABRICATE.md.
struct JointGeometryOptions {
  double clearance = 0.4;      // d: FDM print-in-place gap (0.3-0.5 mm is the usual range)
  double bump_radius = 0.6;    // r_b: protrusion of each friction bump, dimples are r_b + d
  int bumps = 4;               // around the ball's equator (Cali et al. use a ring of bumps)
  double socket_depth = 0.5;   // ball centre below the cut plane, in ball radii: the lip covers
                               // the ball beyond its equator, opening radius sqrt((R+d)^2-(sR)^2)
  double neck_ratio = 0.5;     // neck radius / ball radius
  int sphere_subdivisions = 3; // 1280 triangles per ball
  int cylinder_sides = 48;
};

struct JointSite {
  JointType type = JointType::Ball;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();    // on the cut plane, centre of the section
  Eigen::Vector3d normal = Eigen::Vector3d::UnitY();  // into the child
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();    // hinge axis (made perpendicular to normal)
  double radius = 2.0;                                // ball / knuckle radius R
  double gap = 0.4;                                   // where the child's cut face starts
};

// The centre the mechanism turns about: socket_depth * radius below the plane.
Eigen::Vector3d joint_centre(const JointSite& s, const JointGeometryOptions& o = {});

// Adds the ball (with bumps and neck) or knuckle (with pin and neck) to `child` and subtracts the
// socket (with dimples) or knuckle cavity (with pin holes) from `parent`, by exact booleans. The
// moving surfaces are polyhedra fitted so that the clearance is never below d: the ball inscribed
// in its sphere, the cavity circumscribed about its own.
Status joint_geometry(Mesh& parent, Mesh& child, const JointSite& site, const JointGeometryOptions& o = {});

}  // namespace chimera
