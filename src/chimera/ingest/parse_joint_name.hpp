// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// What a joint's name says: the body part and the side ("b_LeftForeArm_010" is a left arm,
// "Bip01 L Thigh" a left leg, "CTRL_FK_Humerus.L" a left arm, "FrontLeg.L" a left foreleg), from
// the words of the name (split at separators, case changes and digits) checked in priority
// order: wing, tail, head, neck, arm, leg, torso. Names may confirm labels; label_joints does not
// need them (its geometric labelling covers names that say nothing, as "Bone01").
#include <string>
#include <vector>

namespace chimera {

enum class JointKind { None, Torso, Neck, Head, Tail, Arm, Leg, ForeLeg, HindLeg, Wing };

bool is_limb(JointKind p);
// The label word of a kind ("foreleg"), "" for None.
const char* joint_kind_text(JointKind p);

struct JointNameInfo {
  JointKind part = JointKind::None;
  char side = 0;  // 'L', 'R' or 0
};

// The name's words, lower case: "b_LeftForeArm_010" -> b left fore arm 010.
std::vector<std::string> tokenize_joint_name(const std::string& name);
JointNameInfo parse_joint_name(const std::string& name);

}  // namespace chimera
