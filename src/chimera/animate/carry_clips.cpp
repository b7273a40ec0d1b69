// SPDX-License-Identifier: GPL-3.0-or-later
#include "chimera/animate/carry_clips.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <set>

#include "chimera/animate/pose_clip.hpp"

namespace chimera {

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

const SourceClip* pick(const std::vector<const SourceClip*>& clips, const std::string& main_name) {
  const std::string m = lower(main_name);
  for (const auto* c : clips)
    if (!m.empty() && lower(c->clip.name) == m) return c;
  for (const char* w : {"walk", "run", "trot", "idle", "fly", "survey"})
    if (m.find(w) != std::string::npos)
      for (const auto* c : clips)
        if (lower(c->clip.name).find(w) != std::string::npos) return c;
  return clips.front();
}

}  // namespace

Result<CarryResult> carry_clips(const RiggedModel& m, const CarryOptions& o) {
  CarryResult out;
  const Clip* main = nullptr;
  if (!o.main_clip.empty()) {
    main = m.find_clip(o.main_clip);
    if (!main) return bad_input("", "no clip named '" + o.main_clip + "'");
  } else if (!m.clips.empty()) {
    // A walk when main has one: the sources' clips are matched to it, and gaits are what most
    // donors carry; else main's first clip.
    main = &m.clips.front();
    for (const auto& c : m.clips)
      if (lower(c.name).find("walk") != std::string::npos) {
        main = &c;
        break;
      }
  }
  std::map<std::string, std::vector<const SourceClip*>> by_source;
  for (const auto& sc : m.source_clips) by_source[sc.source].push_back(&sc);
  if (!main && by_source.empty()) return bad_input("", "nothing to carry: the model has no clip and no source clip");
  for (const auto& [src, name] : o.source_clip)
    if (!by_source.count(src)) return bad_input("", "no source model named '" + src + "'");

  std::vector<const SourceClip*> chosen;
  for (const auto& [src, clips] : by_source) {
    const SourceClip* c = nullptr;
    if (auto it = o.source_clip.find(src); it != o.source_clip.end()) {
      for (const auto* k : clips)
        if (k->clip.name == it->second) c = k;
      if (!c) return bad_input("", "source model '" + src + "' has no clip named '" + it->second + "'");
    } else {
      c = pick(clips, main ? main->name : "");
    }
    chosen.push_back(c);
  }
  double T = main ? main->duration() : 0.0;
  if (!(T > 0))
    for (const auto* c : chosen) T = std::max(T, c->clip.duration());
  if (!(T > 0)) T = 1.0;  // every clip static: one second of the static pose
  out.duration = T;
  out.main_clip = main ? main->name : "";

  for (const auto* c : chosen) {
    CarriedSource cs;
    cs.source = c->source;
    cs.clip = c->clip.name;
    cs.source_duration = c->clip.duration();
    cs.time_scale = cs.source_duration / T;
    if (auto it = o.phase.find(c->source); it != o.phase.end()) cs.phase = it->second;
    cs.joints = static_cast<int>(c->clip.channels.size());
    out.sources.push_back(cs);
  }

  // Main's own key times are kept among the frames, so that resampling leaves its (linear) motion
  // exactly as it was; the fps grid between them carries the sources.
  std::vector<double> times = frame_times(T, o.fps);
  if (main)
    for (const auto& ch : main->channels)
      for (const auto* tr : {&ch.translation.times, &ch.rotation.times, &ch.scale.times})
        for (double k : *tr)
          if (k >= 0 && k <= T) times.push_back(k);
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end(), [](double a, double b) { return b - a < 1e-6; }), times.end());
  std::vector<std::vector<Trs>> poses;
  poses.reserve(times.size());
  for (double t : times) {
    std::vector<Trs> local = main ? sample_clip(m.skeleton, *main, t) : rest_pose(m.skeleton);
    for (size_t i = 0; i < chosen.size(); ++i) {
      const Clip& c = chosen[i]->clip;
      const double D = out.sources[i].source_duration;
      // The last frame (t = T) is the cycle's end, not a wrap back to its start.
      double u = t / T + out.sources[i].phase;
      u = (t >= T && out.sources[i].phase == 0.0) ? 1.0 : u - std::floor(u);
      const std::vector<Trs> src = sample_clip(m.skeleton, c, u * D);
      for (const auto& ch : c.channels) local[ch.joint] = src[ch.joint];
    }
    poses.push_back(std::move(local));
  }
  out.clip = clip_from_poses(m.skeleton, o.name, times, poses);
  return out;
}

double foot_contact_phase(const RiggedModel& m, const Clip& clip, int joint, int samples) {
  const double D = clip.duration();
  if (!(D > 0) || joint < 0 || joint >= m.skeleton.size()) return 0.0;
  double best = 1e300, phase = 0.0;
  for (int i = 0; i < samples; ++i) {
    const double t = D * i / samples;
    const auto G = global_transforms(m.skeleton, sample_clip(m.skeleton, clip, t));
    if (G[joint](1, 3) < best) best = G[joint](1, 3), phase = static_cast<double>(i) / samples;
  }
  return phase;
}

}  // namespace chimera
