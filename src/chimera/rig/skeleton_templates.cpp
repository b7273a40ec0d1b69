// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/rig/skeleton_templates.hpp"

#include <cmath>
#include <set>

namespace chimera {

namespace {

// Adds midline joints and left/right pairs; a sided joint's parent is the same side's joint.
class Builder {
 public:
  explicit Builder(CharacterClass c) { t_.character_class = c; }

  Builder& mid(const std::string& name, const std::string& parent, const std::string& label,
               Eigen::Vector3d p, double tol, bool optional = false) {
    TemplateJoint j;
    j.name = name;
    j.parent = parent.empty() ? -1 : t_.find(parent);
    j.label = label;
    j.position = p;
    j.mirror = t_.size();
    j.tolerance_deg = tol;
    j.optional = optional;
    t_.joints.push_back(j);
    return *this;
  }
  // `left` is the .L position (x > 0); the .R joint is its mirror image.
  Builder& pair(const std::string& base, const std::string& parent, const std::string& label_base,
                Eigen::Vector3d left, double tol, bool foot = false) {
    for (int side = 0; side < 2; ++side) {
      const std::string sfx = side == 0 ? ".L" : ".R";
      TemplateJoint j;
      j.name = base + sfx;
      const int sided_parent = t_.find(parent + sfx);
      j.parent = sided_parent >= 0 ? sided_parent : t_.find(parent);
      j.label = label_base + sfx;
      j.position = side == 0 ? left : Eigen::Vector3d(-left.x(), left.y(), left.z());
      j.mirror = side == 0 ? t_.size() + 1 : t_.size() - 1;
      j.foot = foot;
      j.tolerance_deg = tol;
      t_.joints.push_back(j);
    }
    return *this;
  }
  SkeletonTemplate take() { return std::move(t_); }

 private:
  SkeletonTemplate t_;
};

using V3 = Eigen::Vector3d;

// Proportions of an adult standing in an A-pose (arms 45 degrees down), between the T-pose of
// rigs and the hanging arms of scanned people; arm directions get a wide tolerance either way.
SkeletonTemplate make_humanoid() {
  Builder b(CharacterClass::Humanoid);
  b.mid("hips", "", "torso", V3(0, 0.53, 0), 30)
      .mid("spine", "hips", "torso", V3(0, 0.64, 0), 35)
      .mid("chest", "spine", "torso", V3(0, 0.76, 0), 35)
      .mid("neck", "chest", "neck", V3(0, 0.845, 0), 40)
      .mid("head", "neck", "head", V3(0, 0.89, 0.01), 40)
      .mid("head_end", "head", "head", V3(0, 1.0, 0.01), 40)
      .pair("shoulder", "chest", "arm", V3(0.03, 0.80, 0), 60)
      .pair("upper_arm", "shoulder", "arm", V3(0.16, 0.80, 0), 60)
      .pair("forearm", "upper_arm", "arm", V3(0.28, 0.68, 0), 75)
      .pair("hand", "forearm", "arm", V3(0.386, 0.574, 0), 100)
      .pair("hand_end", "hand", "arm", V3(0.456, 0.504, 0), 100)
      .pair("thigh", "hips", "leg", V3(0.09, 0.50, 0), 60)
      .pair("shin", "thigh", "leg", V3(0.09, 0.28, 0.01), 30)
      .pair("foot", "shin", "leg", V3(0.09, 0.05, -0.01), 30)
      .pair("toe", "foot", "leg", V3(0.09, 0.0, 0.10), 45, true);
  return b.take();
}

// A horse-like four-legged body one unit long, head raised in front; the tail is optional.
SkeletonTemplate make_quadruped() {
  Builder b(CharacterClass::Quadruped);
  b.mid("hips", "", "torso", V3(0, 0.60, -0.30), 30)
      .mid("spine", "hips", "torso", V3(0, 0.62, -0.05), 30)
      .mid("chest", "spine", "torso", V3(0, 0.60, 0.20), 30)
      .mid("neck", "chest", "neck", V3(0, 0.64, 0.30), 50)
      .mid("head", "neck", "head", V3(0, 0.85, 0.42), 50)
      .mid("head_end", "head", "head", V3(0, 0.82, 0.60), 60)
      .mid("tail", "hips", "tail", V3(0, 0.60, -0.38), 70, true)
      .mid("tail.001", "tail", "tail", V3(0, 0.48, -0.45), 80, true)
      .mid("tail_end", "tail.001", "tail", V3(0, 0.35, -0.48), 90, true)
      .pair("upper_arm", "chest", "foreleg", V3(0.08, 0.52, 0.22), 60)
      .pair("forearm", "upper_arm", "foreleg", V3(0.08, 0.30, 0.22), 30)
      .pair("front_foot", "forearm", "foreleg", V3(0.08, 0.06, 0.22), 30)
      .pair("front_toe", "front_foot", "foreleg", V3(0.08, 0.0, 0.28), 60, true)
      .pair("thigh", "hips", "hindleg", V3(0.08, 0.55, -0.30), 60)
      .pair("shin", "thigh", "hindleg", V3(0.08, 0.32, -0.25), 35)
      .pair("foot", "shin", "hindleg", V3(0.08, 0.08, -0.33), 35)
      .pair("toe", "foot", "hindleg", V3(0.08, 0.0, -0.28), 60, true);
  return b.take();
}

// A biped with a forward-leaning body, a long neck, wings (or small arms) at the chest and a tail
// behind: birds, and the dinosaurs that walk like them.
SkeletonTemplate make_bird() {
  Builder b(CharacterClass::Bird);
  b.mid("hips", "", "torso", V3(0, 0.45, -0.05), 35)
      .mid("spine", "hips", "torso", V3(0, 0.50, 0.05), 45)
      .mid("chest", "spine", "torso", V3(0, 0.52, 0.15), 45)
      .mid("neck", "chest", "neck", V3(0, 0.58, 0.20), 50)
      .mid("neck.001", "neck", "neck", V3(0, 0.75, 0.23), 50)
      .mid("head", "neck.001", "head", V3(0, 0.90, 0.25), 50)
      .mid("head_end", "head", "head", V3(0, 0.92, 0.42), 70)
      .mid("tail", "hips", "tail", V3(0, 0.45, -0.15), 60, true)
      .mid("tail.001", "tail", "tail", V3(0, 0.40, -0.30), 60, true)
      .mid("tail_end", "tail.001", "tail", V3(0, 0.32, -0.50), 70, true)
      .pair("shoulder", "chest", "wing", V3(0.03, 0.54, 0.16), 60)
      .pair("upper_arm", "shoulder", "wing", V3(0.10, 0.54, 0.16), 80)
      .pair("forearm", "upper_arm", "wing", V3(0.20, 0.50, 0.18), 90)
      .pair("hand", "forearm", "wing", V3(0.30, 0.46, 0.20), 100)
      .pair("hand_end", "hand", "wing", V3(0.38, 0.44, 0.20), 100)
      .pair("thigh", "hips", "leg", V3(0.09, 0.43, -0.05), 60)
      .pair("shin", "thigh", "leg", V3(0.10, 0.25, 0.05), 40)
      .pair("foot", "shin", "leg", V3(0.10, 0.07, -0.05), 40)
      .pair("toe", "foot", "leg", V3(0.10, 0.0, 0.06), 60, true);
  return b.take();
}

}  // namespace

int SkeletonTemplate::find(const std::string& name) const {
  for (int j = 0; j < size(); ++j)
    if (joints[j].name == name) return j;
  return -1;
}

std::vector<int> SkeletonTemplate::children(int j) const {
  std::vector<int> c;
  for (int k = 0; k < size(); ++k)
    if (joints[k].parent == j) c.push_back(k);
  return c;
}

const SkeletonTemplate& skeleton_template(CharacterClass c) {
  static const SkeletonTemplate humanoid = make_humanoid();
  static const SkeletonTemplate quadruped = make_quadruped();
  static const SkeletonTemplate bird = make_bird();
  switch (c) {
    case CharacterClass::Quadruped: return quadruped;
    case CharacterClass::Bird: return bird;
    default: return humanoid;
  }
}

Skeleton template_skeleton(const SkeletonTemplate& t) {
  Skeleton s;
  for (const TemplateJoint& tj : t.joints) {
    Joint j;
    j.name = tj.name;
    j.parent = tj.parent;
    j.label = tj.label;
    j.rest.t = tj.parent < 0 ? tj.position : Eigen::Vector3d(tj.position - t.joints[tj.parent].position);
    s.joints.push_back(j);
  }
  rebind_to_rest(s);
  return s;
}

std::string validate_template(const SkeletonTemplate& t) {
  if (t.joints.empty()) return "template has no joints";
  std::set<std::string> names;
  int roots = 0;
  for (int j = 0; j < t.size(); ++j) {
    const TemplateJoint& tj = t.joints[j];
    if (!names.insert(tj.name).second) return "duplicate joint name " + tj.name;
    if (tj.parent >= j) return "joint " + tj.name + " precedes its parent";
    if (tj.parent < 0 && ++roots > 1) return "template has more than one root";
    if (!tj.position.allFinite()) return "joint " + tj.name + " has a non-finite position";
    if (tj.mirror < 0 || tj.mirror >= t.size() || t.joints[tj.mirror].mirror != j)
      return "joint " + tj.name + " has no consistent mirror";
    const Eigen::Vector3d m = t.joints[tj.mirror].position;
    if (std::abs(m.x() + tj.position.x()) > 1e-12 || std::abs(m.y() - tj.position.y()) > 1e-12 ||
        std::abs(m.z() - tj.position.z()) > 1e-12)
      return "joint " + tj.name + " is not the mirror image of " + t.joints[tj.mirror].name;
    if (tj.parent >= 0 && (tj.position - t.joints[tj.parent].position).norm() < 1e-9)
      return "joint " + tj.name + " coincides with its parent";
  }
  return {};
}

}  // namespace chimera
