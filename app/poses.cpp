// SPDX-License-Identifier: GPL-3.0-or-later
// chimera poses: N samples of a clip as posed meshes (.glb re-bound in that pose, and .obj) plus
// poses.json with every joint's local and model-space transform per pose.
#include <nlohmann/json.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "chimera/animate/named_poses.hpp"
#include "chimera/core/skinning.hpp"
#include "chimera/core/file.hpp"
#include "chimera/io/load.hpp"
#include "chimera/io/save.hpp"
#include "cli.hpp"

namespace chimera::app {

namespace fs = std::filesystem;

int run_poses(const PosesArgs& a) {
  auto r = io::load_model(a.in);
  if (!r) return report(r.error());
  const RiggedModel& m = r.value();
  if (!m.rigged()) return report(bad_input(a.in, "the model has no skeleton"));
  auto poses = sample_poses(m, a.clip, a.samples);
  if (!poses) {
    Error e = poses.error();
    e.file = a.in;
    return report(e);
  }
  std::error_code ec;
  fs::create_directories(a.out, ec);
  if (ec) return report(bad_input(a.out, "cannot create the directory: " + ec.message()));

  nlohmann::json all = nlohmann::json::array();
  for (size_t i = 0; i < poses->size(); ++i) {
    const NamedPose& p = (*poses)[i];
    RiggedModel posed = m;
    posed.mesh.V = pose_vertices(m, p.local);
    posed.mesh.N.resize(0, 3);
    posed.mesh.FN.resize(0, 3);
    for (int j = 0; j < posed.skeleton.size(); ++j) posed.skeleton.joints[j].rest = p.local[j];
    rebind_to_rest(posed.skeleton);
    posed.clips.clear();
    posed.source_clips.clear();
    char stem[64];
    std::snprintf(stem, sizeof stem, "pose_%03zu", i);
    const fs::path glb = fs::path(a.out) / (std::string(stem) + ".glb"), obj = fs::path(a.out) / (std::string(stem) + ".obj");
    if (Status s = io::save_model(posed, glb); !s) return report(s.error());
    if (Status s = io::save_model(posed, obj); !s) return report(s.error());
    const auto G = global_transforms(m.skeleton, p.local);
    nlohmann::json joints = nlohmann::json::array();
    for (int j = 0; j < m.skeleton.size(); ++j) {
      const Trs& l = p.local[j];
      std::vector<double> g(16);
      for (int c = 0; c < 4; ++c)
        for (int rr = 0; rr < 4; ++rr) g[c * 4 + rr] = G[j](rr, c);  // column-major, as glTF
      joints.push_back({{"name", m.skeleton.joints[j].name},
                        {"label", m.skeleton.joints[j].label},
                        {"translation", {l.t.x(), l.t.y(), l.t.z()}},
                        {"rotation", {l.r.x(), l.r.y(), l.r.z(), l.r.w()}},
                        {"scale", {l.s.x(), l.s.y(), l.s.z()}},
                        {"global", g}});
    }
    all.push_back({{"name", p.name}, {"clip", p.clip}, {"time_s", p.time}, {"glb", glb.filename().string()},
                   {"obj", obj.filename().string()}, {"joints", joints}});
  }
  nlohmann::json doc{{"input", a.in}, {"clip", a.clip}, {"samples", a.samples}, {"poses", all}};
  const fs::path json_path = fs::path(a.out) / "poses.json";
  Status s = write_via_temporary(json_path, [&](const fs::path& tmp) -> Status {
    std::FILE* f = std::fopen(tmp.string().c_str(), "wb");
    if (!f) return internal_error(json_path.string(), "cannot create file");
    const std::string text = doc.dump(1) + "\n";
    const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
    if (std::fclose(f) != 0 || !ok) return internal_error(json_path.string(), "write failed (disk full?)");
    return Status();
  });
  if (!s) return report(s.error());
  if (a.json) {
    std::cout << nlohmann::json{{"input", a.in}, {"output", a.out}, {"clip", a.clip}, {"samples", a.samples},
                                {"files", 2 * a.samples + 1}}
                     .dump(2)
              << "\n";
  } else {
    std::printf("wrote %d poses of '%s' to %s (.glb, .obj and poses.json)\n", a.samples, a.clip.c_str(), a.out.c_str());
  }
  return kExitOk;
}

}  // namespace chimera::app
