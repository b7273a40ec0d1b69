// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/ingest/parse_joint_name.hpp"

#include <cctype>

namespace chimera {

namespace {

bool starts_with(const std::string& s, const char* p) { return s.rfind(p, 0) == 0; }
bool contains(const std::string& s, const char* p) { return s.find(p) != std::string::npos; }

// The part a single word names, or None. Checked in priority order over all words of a name, so
// that "Bip01 L Thigh" is a leg, not the torso "Bip01" prefix, and "HeadTop_End" a head.
JointKind word_part(const std::string& w, int level) {
  switch (level) {
    case 0:
      return contains(w, "wing") ? JointKind::Wing : JointKind::None;
    case 1:
      return contains(w, "tail") ? JointKind::Tail : JointKind::None;
    case 2:
      for (const char* k : {"head", "skull", "jaw", "eye", "ear", "nose", "mouth", "tongue", "teeth", "tooth",
                            "brow", "chin", "cheek", "face", "snout", "muzzle", "beak", "horn", "antler"})
        if (starts_with(w, k)) return JointKind::Head;
      if (contains(w, "head") || w == "lid" || w == "lip") return JointKind::Head;
      return JointKind::None;
    case 3:
      return contains(w, "neck") ? JointKind::Neck : JointKind::None;
    case 4:
      if (starts_with(w, "armature")) return JointKind::None;
      for (const char* k : {"arm", "hand", "finger", "thumb", "pinky", "shoulder", "clavicle", "collar", "elbow",
                            "wrist", "humerus", "radius", "ulna", "palm", "carpal"})
        if (contains(w, k)) return JointKind::Arm;
      if (w == "index" || w == "middle" || w == "ring") return JointKind::Arm;
      return JointKind::None;
    case 5:
      for (const char* k : {"leg", "thigh", "shin", "calf", "knee", "foot", "feet", "ankle", "heel", "femur",
                            "tibia", "fibula", "paw", "hoof"})
        if (contains(w, k)) return JointKind::Leg;
      if (starts_with(w, "toe")) return JointKind::Leg;
      return JointKind::None;
    case 6:
      for (const char* k : {"hip", "pelvis", "spin", "chest", "torso", "root", "body", "rib", "belly", "abdomen",
                            "waist", "trunk", "armature", "cog", "center", "centre", "bip", "stomach"})
        if (starts_with(w, k)) return JointKind::Torso;
      return JointKind::None;
    default:
      return JointKind::None;
  }
}

}  // namespace

bool is_limb(JointKind p) { return p == JointKind::Arm || p == JointKind::Leg || p == JointKind::ForeLeg || p == JointKind::HindLeg || p == JointKind::Wing; }

const char* joint_kind_text(JointKind p) {
  switch (p) {
    case JointKind::Torso: return "torso";
    case JointKind::Neck: return "neck";
    case JointKind::Head: return "head";
    case JointKind::Tail: return "tail";
    case JointKind::Arm: return "arm";
    case JointKind::Leg: return "leg";
    case JointKind::ForeLeg: return "foreleg";
    case JointKind::HindLeg: return "hindleg";
    case JointKind::Wing: return "wing";
    default: return "";
  }
}

// "b_LeftForeArm_010" -> b left fore arm 010; "Finger1.L.002" -> finger 1 l 002;
// "mixamorig:LeftUpLeg" -> mixamorig left up leg; "CTRL_FK_Humerus.L" -> ctrl fk humerus l.
std::vector<std::string> tokenize_joint_name(const std::string& name) {
  std::vector<std::string> out;
  std::string cur;
  auto flush = [&] {
    if (!cur.empty()) out.push_back(cur);
    cur.clear();
  };
  for (size_t i = 0; i < name.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(name[i]);
    if (!std::isalnum(c)) {
      flush();
      continue;
    }
    if (!cur.empty()) {
      const unsigned char prev = static_cast<unsigned char>(name[i - 1]);
      const bool digit_change = std::isdigit(c) != std::isdigit(prev);
      const bool lower_upper = std::islower(prev) && std::isupper(c);
      // "FKHumerus": split before the capital that starts a lower-case word.
      const bool acronym_end = std::isupper(prev) && std::isupper(c) && i + 1 < name.size() &&
                               std::islower(static_cast<unsigned char>(name[i + 1]));
      if (digit_change || lower_upper || acronym_end) flush();
    }
    cur.push_back(static_cast<char>(std::tolower(c)));
  }
  flush();
  return out;
}

JointNameInfo parse_joint_name(const std::string& name) {
  JointNameInfo info;
  std::vector<std::string> words = tokenize_joint_name(name), rest;
  for (std::string w : words) {
    char side = 0;
    if (w == "l" || w == "left" || w == "lf" || w == "lft") side = 'L';
    else if (w == "r" || w == "right" || w == "rt" || w == "rgt") side = 'R';
    else if (starts_with(w, "left") && w.size() > 4) { side = 'L'; w = w.substr(4); }
    else if (starts_with(w, "right") && w.size() > 5) { side = 'R'; w = w.substr(5); }
    if (side && !info.side) info.side = side;
    if (side && (w == "l" || w == "r" || w == "left" || w == "right" || w == "lf" || w == "lft" || w == "rt" || w == "rgt"))
      continue;
    rest.push_back(w);
  }
  for (int level = 0; level < 7 && info.part == JointKind::None; ++level)
    for (const auto& w : rest)
      if (JointKind p = word_part(w, level); p != JointKind::None) {
        info.part = p;
        // A sided hip or pelvis joint is the top of a leg ("Hip.L" under "Hips").
        if (p == JointKind::Torso && info.side && (starts_with(w, "hip") || starts_with(w, "pelvis"))) info.part = JointKind::Leg;
        break;
      }
  // Quadruped rigs name their legs front/back: "FrontLeg.L", "leg_hind_R", "BackFoot".
  if (info.part == JointKind::Leg)
    for (const auto& w : rest) {
      if (w == "front" || w == "fore" || starts_with(w, "foreleg") || starts_with(w, "frontleg")) info.part = JointKind::ForeLeg;
      if (w == "hind" || w == "back" || w == "rear" || starts_with(w, "hindleg") || starts_with(w, "backleg")) info.part = JointKind::HindLeg;
    }
  return info;
}

}  // namespace chimera
