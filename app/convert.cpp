// SPDX-License-Identifier: GPL-3.0-or-later
#include <nlohmann/json.hpp>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <iostream>

#include "chimera/core/skinning.hpp"
#include "chimera/io/load.hpp"
#include "chimera/io/save.hpp"
#include "cli.hpp"

namespace chimera::app {

namespace {

// Applies "CLIP@SECONDS": the mesh takes that pose, and the skeleton is re-bound there so the
// written file shows it as its rest pose.
Status apply_pose(RiggedModel& m, const std::string& spec, const std::string& file) {
  const auto at = spec.rfind('@');
  if (at == std::string::npos) return bad_input(file, "--pose wants CLIP@SECONDS, got '" + spec + "'");
  const std::string name = spec.substr(0, at), secs = spec.substr(at + 1);
  double t = 0;
  const auto [p, ec] = std::from_chars(secs.data(), secs.data() + secs.size(), t);
  if (ec != std::errc() || p != secs.data() + secs.size() || !std::isfinite(t) || t < 0)
    return bad_input(file, "--pose time '" + secs + "' is not a non-negative number of seconds");
  const Clip* clip = m.find_clip(name);
  if (!clip) {
    std::string names;
    for (const auto& c : m.clips) names += (names.empty() ? "" : ", ") + c.name;
    return bad_input(file, "no clip named '" + name + "' (clips: " + (names.empty() ? "none" : names) + ")");
  }
  const auto local = sample_clip(m.skeleton, *clip, t);
  m.mesh.V = pose_vertices(m, local);
  m.mesh.N.resize(0, 3);
  m.mesh.FN.resize(0, 3);
  for (int j = 0; j < m.skeleton.size(); ++j) m.skeleton.joints[j].rest = local[j];
  rebind_to_rest(m.skeleton);
  return Status();
}

}  // namespace

int run_convert(const ConvertArgs& a) {
  if (a.height_mm > 0 && a.units != "mm") return report(bad_input(a.out, "--height-mm needs --units mm"));
  io::LoadOptions lo;
  for (const auto& f : a.anims) lo.extra_clips.emplace_back(f);
  auto loaded = io::load_model_with_warnings(a.in, lo);
  if (!loaded) return report(loaded.error());
  RiggedModel& m = loaded->model;
  if (!a.pose.empty())
    if (Status s = apply_pose(m, a.pose, a.in); !s) return report(s.error());

  io::SaveOptions so;
  so.units = a.units == "mm" ? io::Units::Millimetres : io::Units::Model;
  so.height_mm = a.height_mm;
  if (Status s = io::save_model(m, a.out, so); !s) return report(s.error());
  warn(a.in, loaded->warnings);

  if (a.json) {
    nlohmann::json j{{"input", a.in}, {"output", a.out}, {"vertices", m.mesh.num_vertices()},
                     {"triangles", m.mesh.num_faces()}, {"joints", m.skeleton.size()}, {"clips", m.clips.size()}};
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf("wrote %s (%d vertices, %d triangles, %d joints, %zu clips)\n", a.out.c_str(), m.mesh.num_vertices(),
                m.mesh.num_faces(), m.skeleton.size(), m.clips.size());
  }
  return kExitOk;
}

}  // namespace chimera::app
