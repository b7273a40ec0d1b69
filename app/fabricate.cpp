// SPDX-License-Identifier: GPL-3.0-or-later
// chimera fabricate: the print files of a posable, balanced figure.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "chimera/fabricate/fabricate_model.hpp"
#include "chimera/io/load.hpp"
#include "cli.hpp"
#include "fabricate_output.hpp"
#include "trace_sink.hpp"

namespace chimera::app {

int run_fabricate(const FabricateArgs& a) {
  auto loaded = io::load_model(a.input);
  if (!loaded) return report(loaded.error());
  const RiggedModel& m = *loaded;
  if (!m.rigged()) return report(bad_input(a.input, "the model has no skeleton; fabricate needs a rigged model"));
  FabricateOptions o;
  o.height_mm = a.height_mm;
  o.joint.clearance = a.clearance_mm;
  o.balance.min_margin = a.min_margin_mm;
  o.keep_joints = a.keep_joints;
  o.drop_poses = a.drop_poses;
  if (!(a.height_mm > 0) || !std::isfinite(a.height_mm)) return report(bad_input("", "--height-mm must be positive"));
  if (!(a.clearance_mm > 0) || !std::isfinite(a.clearance_mm)) return report(bad_input("", "--clearance-mm must be positive"));
  if (!(a.min_margin_mm > 0) || !std::isfinite(a.min_margin_mm)) return report(bad_input("", "--min-margin-mm must be positive"));
  if (a.pose_count < 1) return report(bad_input("", "--pose-count must be at least 1"));
  for (const auto& spec : a.joint_types) {
    const auto eq = spec.find('=');
    const auto type = eq == std::string::npos ? std::nullopt : parse_joint_type(spec.substr(eq + 1));
    if (!type) return report(bad_input("", "--joint wants NAME=ball or NAME=hinge, got '" + spec + "'"));
    o.joint_types[spec.substr(0, eq)] = *type;
  }
  if (!a.pins_file.empty()) {
    auto pins = read_pins(a.pins_file);
    if (!pins) return report(pins.error());
    o.pins = std::move(*pins);
  }
  o.trace = stderr_trace_if("CHIMERA_DEBUG_FABRICATE");
  auto poses = choose_poses(m, a.input, a.clip, a.poses_file, a.pose_count,
                            a.key_poses == "even" ? KeyPoseChoice::Even : KeyPoseChoice::Standing, o.trace);
  if (!poses) return report(poses.error());
  const bool tty = isatty(fileno(stderr)) && !a.json;
  if (tty)
    o.progress = [](double fraction, const std::string& step) {
      std::fprintf(stderr, "\rfabricate: %3.0f%% %-12s", 100 * fraction, step.c_str());
      std::fflush(stderr);
    };
  auto r = fabricate_model(m, *poses, o);
  if (tty) std::fprintf(stderr, "\r\033[K");
  if (!r) {
    Error e = r.error();
    if (e.file.empty()) e.file = a.input;
    return report(e);
  }
  const auto out = std::filesystem::absolute(a.out);
  auto rep = write_fabrication(*r, o, a.input, out);
  if (!rep) return report(rep.error());
  if (a.json)
    std::cout << rep->dump(2) << "\n";
  else
    std::printf("%s: %zu pieces, %zu poses standing, carved %.0f mm^3, min clearance %.2f mm, min wall %.2f mm\n",
                out.string().c_str(), r->pieces.size(), r->posed.size(), r->balance.carved_volume, r->min_clearance,
                r->min_wall);
  return kExitOk;
}

}  // namespace chimera::app
