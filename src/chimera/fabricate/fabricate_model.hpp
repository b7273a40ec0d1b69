// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The whole fabricate stage (paper section 5): skeleton optimization, cut into rigid pieces,
// printable joints, multi-pose balancing. Everything at print scale in millimetres, +Y up inside
// (the repository's frame); writers turn it +Z up.
#include <Eigen/Core>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "chimera/core/mesh.hpp"
#include "chimera/core/model.hpp"
#include "chimera/core/status.hpp"
#include "chimera/core/trace.hpp"
#include "chimera/fabricate/balance_poses.hpp"
#include "chimera/fabricate/estimate_joint_type.hpp"
#include "chimera/fabricate/fit_joint_sphere.hpp"
#include "chimera/fabricate/joint_geometry.hpp"
#include "chimera/fabricate/motion_extent.hpp"
#include "chimera/fabricate/prune_joints.hpp"
#include "chimera/fabricate/select_key_poses.hpp"

namespace chimera {

struct FabricateOptions {
  double height_mm = 120.0;
  double min_wall_mm = 1.6;        // 4 perimeters of a 0.4 mm nozzle (docs/FABRICATE.md)
  double min_ball_radius_mm = 2.0; // below this a ball's neck (1 mm) would snap
  double ball_fill = 0.85;         // ball radius = fill * (section inradius - clearance - wall)
  JointGeometryOptions joint;      // clearance (0.4 mm), bumps
  PruneOptions prune;
  JointTypeOptions type;
  BalanceOptions balance;
  std::vector<std::string> keep_joints;          // --keep-joint
  std::map<std::string, JointType> joint_types;  // --joint NAME=TYPE
  std::vector<int> drop_poses;                   // --drop-pose K (0-based)
  // Called as each step starts (fraction of the whole done so far, step name). A caller that wants
  // to stop may throw from it: fabricate_model returns that as an error and writes nothing.
  std::function<void(double fraction, const std::string& step)> progress;
  // Pins (studio, --pins): per joint, the directions (unit, model rest frame) its part may leave
  // the main shape in; joint_from_pins turns them into the type and limits. --joint wins.
  std::map<std::string, std::vector<Eigen::Vector3d>> pins;
  // Diagnostic lines (mechanism sites, pieces, piece poses, supports, cuts; core/trace.hpp).
  Trace trace;
};

// Poses in the model's own units: `key` are balanced and written, `motion` (a denser sampling of
// the same motion, or the key poses again) decide rho and the joint types.
struct PoseSet {
  std::vector<Pose> key;
  std::vector<std::string> names;
  std::vector<Pose> motion;
};

struct FabricatedJoint {
  std::string name, label;
  bool keep = false;
  std::string reason;
  double rho = 0.0;
  JointSphere sphere;            // mm
  double section_area = 0.0;     // mm^2
  int piece = -1;                // the piece this joint starts (kept joints)
  int parent_piece = -1;
  JointMechanism mechanism;
  JointSite site;                // mm
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // the mechanism's centre of rotation
  double clearance = 0.0;        // measured between the mechanism's moving surfaces
  double piece_gap = 0.0;        // closest approach of the two pieces within 3 radii
  double wall = 0.0;             // measured around the socket
};

struct FabricatedPiece {
  std::string name;
  int joint = -1;
  int parent = -1;
  Mesh mesh;  // mm, rest pose, +Y up, closed
  double volume = 0.0;
};

struct FabricationResult {
  double scale = 1.0;  // mm per model unit
  std::vector<FabricatedJoint> joints;
  std::vector<FabricatedPiece> pieces;
  std::vector<int> pose_ids;            // indices into the input key poses (after --drop-pose)
  std::vector<std::string> pose_names;
  std::vector<PiecePose> piece_poses;   // settled (tipped to rest), before grounding
  std::vector<double> tilt_deg;         // how far each pose tipped to rest
  BalanceResult balance;
  std::vector<Mesh> posed;              // assembled, grounded, per kept pose
  double min_clearance = 0.0, min_wall = 0.0;
  double dropped_volume = 0.0;  // stray bits of a cut that could not be reunited (mm^3)
  std::vector<std::pair<std::string, double>> timings;  // step, seconds
};

// Errors (BadInput): not rigged, no poses, unknown joint names, a height at which a kept joint's
// walls would be thinner than min_wall_mm, poses that no carving balances (named, with their
// margins; --drop-pose removes them).
Result<FabricationResult> fabricate_model(const RiggedModel& model, const PoseSet& poses, const FabricateOptions& o = {});

// Standing: the instants where the skinned figure stands best (select_key_poses), which for a
// gait are the planted frames. Even: evenly over the clip's duration.
enum class KeyPoseChoice { Standing, Even };

// The poses of a clip: `count` key poses, and 24 motion samples evenly over its duration (these
// decide rho and the joint types).
PoseSet clip_poses(const RiggedModel& m, const Clip& c, int count, KeyPoseChoice choice = KeyPoseChoice::Standing,
                   const Trace& trace = {});

}  // namespace chimera
