// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include "chimera/ingest/parse_joint_name.hpp"

using namespace chimera;

TEST(ParseJointName, TokenizeSplitsSeparatorsCaseChangesAndDigits) {
  EXPECT_EQ(tokenize_joint_name("b_LeftForeArm_010"), (std::vector<std::string>{"b", "left", "fore", "arm", "010"}));
  EXPECT_EQ(tokenize_joint_name("CTRL_FKHumerus.L"), (std::vector<std::string>{"ctrl", "fk", "humerus", "l"}));
  EXPECT_EQ(tokenize_joint_name("mixamorig:LeftUpLeg"), (std::vector<std::string>{"mixamorig", "left", "up", "leg"}));
  EXPECT_TRUE(tokenize_joint_name("__").empty());
}

TEST(ParseJointName, PartAndSideFromTheRigsNamingSchemes) {
  struct Case {
    const char* name;
    JointKind part;
    char side;
  };
  for (const Case& c : {Case{"b_LeftForeArm_010", JointKind::Arm, 'L'}, Case{"Bip01 L Thigh", JointKind::Leg, 'L'},
                        Case{"Bip01 Spine1", JointKind::Torso, 0}, Case{"CTRL_FK_Humerus.R", JointKind::Arm, 'R'},
                        Case{"FrontLeg.L", JointKind::ForeLeg, 'L'}, Case{"leg_hind_R", JointKind::HindLeg, 'R'},
                        Case{"HeadTop_End", JointKind::Head, 0}, Case{"Hip.L", JointKind::Leg, 'L'},
                        Case{"Hips", JointKind::Torso, 0}, Case{"Tail_4", JointKind::Tail, 0},
                        Case{"wing.R.002", JointKind::Wing, 'R'}, Case{"Bone01", JointKind::None, 0},
                        Case{"joint17", JointKind::None, 0}}) {
    const JointNameInfo info = parse_joint_name(c.name);
    EXPECT_EQ(info.part, c.part) << c.name;
    EXPECT_EQ(info.side, c.side) << c.name;
  }
  EXPECT_STREQ(joint_kind_text(JointKind::ForeLeg), "foreleg");
  EXPECT_STREQ(joint_kind_text(JointKind::None), "");
  EXPECT_TRUE(is_limb(JointKind::Wing));
  EXPECT_FALSE(is_limb(JointKind::Tail));
}
