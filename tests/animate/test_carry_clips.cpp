// SPDX-License-Identifier: GPL-3.0-or-later
// Provenance through merge, the glTF round trip of source clips, and carry_clips on a real merge.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "chimera/animate/carry_clips.hpp"
#include "chimera/io/load.hpp"
#include "chimera/io/save.hpp"
#include "chimera/merge/merge_part.hpp"
#include "../cli/process.hpp"
#include "../shared/ingested.hpp"

using namespace chimera;
namespace fs = std::filesystem;

namespace {

double turn(const Trs& a, const Trs& b) { return a.r.angularDistance(b.r); }

TEST(CarryClips, CesiumManHeadOntoFoxKeepsBothMotions) {
  const auto& fox_r = test::ingested("fox/Fox.glb");
  const auto& man_r = test::ingested("cesium_man/CesiumMan.glb");
  ASSERT_TRUE(fox_r.ok()) << fox_r.error().what();
  ASSERT_TRUE(man_r.ok()) << man_r.error().what();
  const RiggedModel& fox = fox_r.value();
  const RiggedModel& man = man_r.value();
  ASSERT_FALSE(man.clips.empty());
  auto merged = merge_part(fox, man, "head");
  ASSERT_TRUE(merged.ok()) << merged.error().what();
  const RiggedModel& m = merged->model;
  EXPECT_EQ(validate_model(m), "");

  // Provenance: every joint names its source, the head's joints CesiumMan.
  std::vector<int> head_joints;
  for (int j = 0; j < m.skeleton.size(); ++j) {
    const Joint& jt = m.skeleton.joints[j];
    EXPECT_FALSE(jt.source_model.empty()) << jt.name;
    if (jt.source_model == man.meta.name) {
      head_joints.push_back(j);
      EXPECT_GE(man.skeleton.find(jt.source_joint), 0) << jt.source_joint;
    }
  }
  ASSERT_FALSE(head_joints.empty());
  ASSERT_FALSE(m.source_clips.empty());
  for (const auto& sc : m.source_clips) {
    EXPECT_EQ(sc.source, man.meta.name);
    for (const auto& ch : sc.clip.channels) EXPECT_EQ(m.skeleton.joints[ch.joint].source_model, man.meta.name);
  }
  // Main's clips still play unchanged on main's joints (merge keeps them as they were).
  ASSERT_EQ(m.clips.size(), fox.clips.size());

  // Round trip through glb: the source clips and provenance survive, and the clip count does not
  // grow (source clips are not mistaken for main's).
  const chimera::test::ScratchDir scratch;  // this test's own folder (mkdtemp), removed after
  const fs::path dir = scratch.path();
  const fs::path file = dir / "fox_cesium_head.glb";
  ASSERT_TRUE(io::save_model(m, file).ok());
  auto back = io::load_model(file);
  ASSERT_TRUE(back.ok()) << back.error().what();
  EXPECT_EQ(back->clips.size(), m.clips.size());
  ASSERT_EQ(back->source_clips.size(), m.source_clips.size());
  EXPECT_EQ(back->source_clips[0].source, m.source_clips[0].source);
  EXPECT_EQ(back->source_clips[0].clip.name, m.source_clips[0].clip.name);
  EXPECT_EQ(back->source_clips[0].clip.channels.size(), m.source_clips[0].clip.channels.size());
  for (int j = 0; j < m.skeleton.size(); ++j) {
    EXPECT_EQ(back->skeleton.joints[j].source_model, m.skeleton.joints[j].source_model);
    EXPECT_EQ(back->skeleton.joints[j].source_joint, m.skeleton.joints[j].source_joint);
  }

  // Carry: the fox walks, the head moves as it did on CesiumMan, retimed to the fox's cycle.
  CarryOptions o;
  o.main_clip = fox.find_clip("Walk") ? "Walk" : fox.clips.front().name;
  auto c = carry_clips(*back, o);
  ASSERT_TRUE(c.ok()) << c.error().what();
  const Clip* main_clip = back->find_clip(o.main_clip);
  ASSERT_NE(main_clip, nullptr);
  EXPECT_NEAR(c->duration, main_clip->duration(), 1e-9);
  ASSERT_EQ(c->sources.size(), 1u);
  const CarriedSource& s = c->sources[0];
  EXPECT_NEAR(s.time_scale, s.source_duration / c->duration, 1e-12);
  std::printf("carried %s '%s' (%.3f s) onto '%s' (%.3f s): time scale %.3f\n", s.source.c_str(), s.clip.c_str(),
              s.source_duration, o.main_clip.c_str(), c->duration, s.time_scale);
  const Skeleton& sk = back->skeleton;
  double head_motion = 0;
  const double T = c->duration;
  for (int i = 0; i <= 20; ++i) {
    const double t = T * i / 20;
    const auto carried = sample_clip(sk, c->clip, t);
    const auto src = sample_clip(sk, back->source_clips[0].clip, t * s.time_scale);
    const auto fox_pose = sample_clip(sk, *main_clip, t);
    for (int j : head_joints) {
      head_motion = std::max(head_motion, turn(carried[j], sk.joints[j].rest));
      if (i > 0 && i < 20) EXPECT_LT(turn(carried[j], src[j]), 0.05) << sk.joints[j].name << " at " << t;
    }
    for (const auto& ch : main_clip->channels) {
      if (sk.joints[ch.joint].source_model == man.meta.name) continue;
      EXPECT_LT(turn(carried[ch.joint], fox_pose[ch.joint]), 0.05) << sk.joints[ch.joint].name << " at " << t;
    }
  }
  EXPECT_GT(head_motion, 0.01) << "the head does not animate";

  // The mismatch of the two gaits' foot contacts, for docs/ANIMATE.md.
  auto lowest_foot = [](const RiggedModel& r) {
    for (int j = r.skeleton.size() - 1; j >= 0; --j)
      if (r.skeleton.joints[j].label == "leg.L" || r.skeleton.joints[j].label == "hindleg.L") return j;
    return -1;
  };
  const Clip* man_walk = &man.clips.front();
  std::printf("foot contact phase: %s '%s' %.3f, %s '%s' %.3f\n", fox.meta.name.c_str(), main_clip->name.c_str(),
              foot_contact_phase(fox, *fox.find_clip(main_clip->name), lowest_foot(fox)), man.meta.name.c_str(),
              man_walk->name.c_str(), foot_contact_phase(man, *man_walk, lowest_foot(man)));
}

TEST(CarryClips, ErrorsNameTheMissingClip) {
  RiggedModel m;
  auto none = carry_clips(m);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.error().message.find("nothing to carry"), std::string::npos);
  CarryOptions o;
  o.main_clip = "Fly";
  auto missing = carry_clips(m, o);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("'Fly'"), std::string::npos);
}

}  // namespace
