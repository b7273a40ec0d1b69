// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Template skeletons of the character classes that embed_skeleton fits into unrigged meshes.
//
// Each template is a joint tree with names, labels from the project vocabulary and rest positions
// in the canonical frame: +Y up, +Z forward, x = 0 the symmetry plane (+X is the character's
// left), resting on y = 0, height 1. The positions carry the proportions (bone length ratios) and
// the bone directions the embedding is allowed to deviate from by `tolerance_deg`.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "chimera/core/model.hpp"
#include "chimera/core/skeleton.hpp"

namespace chimera {

struct TemplateJoint {
  std::string name;   // Blender style: the bone that starts here; ".L"/".R" for sided joints
  int parent = -1;    // earlier joint, -1 for the root
  std::string label;  // "torso", "neck", "head", "tail", "arm.L", "leg.L", "foreleg.L", ...
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // canonical frame, height 1
  int mirror = -1;    // the joint's mirror image (itself on the midline)
  bool foot = false;  // touches the ground in the rest pose
  // Largest angle between the embedded bone (parent -> this joint) and the template's before the
  // direction penalty starts; wide for limbs whose rest pose varies (arms up, down or in T-pose).
  double tolerance_deg = 30.0;
  // The chain ending here may be missing in the mesh (a tail); the embedding drops it then.
  bool optional = false;
};

struct SkeletonTemplate {
  CharacterClass character_class = CharacterClass::Unknown;
  std::vector<TemplateJoint> joints;  // parents precede children

  int size() const { return static_cast<int>(joints.size()); }
  int find(const std::string& name) const;  // -1 if absent
  std::vector<int> children(int j) const;
};

// Humanoid: pelvis root, spine, chest, neck, head; arms with shoulder, upper arm, forearm, hand;
// legs with thigh, shin, foot, toe. Quadruped: pelvis, spine, chest, neck, head, tail, fore and
// hind legs. Bird: a biped with wings instead of arms, a forward-leaning body and a tail.
// Unknown falls back to the humanoid.
const SkeletonTemplate& skeleton_template(CharacterClass c);

// The template as a Skeleton in its canonical frame: rest translations from the positions,
// identity rotations, inverse binds set by rebind_to_rest.
Skeleton template_skeleton(const SkeletonTemplate& t);

// Empty string when the template is well formed (parents ordered, mirrors paired, finite).
std::string validate_template(const SkeletonTemplate& t);

}  // namespace chimera
