// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// What `chimera fabricate` and the studio's fabricate job share: reading poses and pins, the
// report, and writing the print files (pieces/*.stl, print.3mf, poses/pose_K.stl, report.json)
// into a temporary sibling directory renamed into place at the end.
#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "chimera/core/status.hpp"
#include "chimera/fabricate/fabricate_model.hpp"

namespace chimera::app {

using Pins = std::map<std::string, std::vector<Eigen::Vector3d>>;

// {"poses": [{"name": "...", "joints": {"NAME": {"rotation": [x, y, z, w], "translation": [...]}}}]}
// Rotations are the joints' local rotations (as in glTF), or "rotate_deg": [x, y, z] turns from the
// rest rotation about the joint's local axes; unnamed joints keep their rest pose. `where` names
// the source in errors.
Result<PoseSet> parse_poses(const nlohmann::json& j, const Skeleton& sk, const std::string& where);
Result<PoseSet> read_poses(const std::string& path, const Skeleton& sk);

// {"JOINT": [[x, y, z], ...], ...}: pin directions in the model's rest frame (+Y up). Each pin must
// be a finite non-zero 3-vector (normalized here); joint names are checked by fabricate_model.
Result<Pins> parse_pins(const nlohmann::json& j, const std::string& where);
Result<Pins> read_pins(const std::string& path);

// The poses: from `poses_file` when given, else `pose_count` key poses (chosen by `choice`) of the
// clip named `clip`, else of the first clip.
Result<PoseSet> choose_poses(const RiggedModel& m, const std::string& input, const std::string& clip,
                             const std::string& poses_file, int pose_count,
                             KeyPoseChoice choice = KeyPoseChoice::Standing, const Trace& trace = {});

// report.json (mm, +Z up).
nlohmann::json report_json(const FabricationResult& r, const FabricateOptions& o, const std::string& in);

// Writes every output file of `r` into `out` (replaced when it exists): everything goes into a
// temporary sibling first and is renamed at the end, so `out` is never half written. `extra` may
// add files to the temporary directory before the rename. Returns the report.
Result<nlohmann::json> write_fabrication(const FabricationResult& r, const FabricateOptions& o, const std::string& in,
                                         const std::filesystem::path& out,
                                         const std::function<Status(const std::filesystem::path& tmp)>& extra = {});

// A piece name made safe as a file name (what pieces/NAME.stl uses).
std::string piece_file_name(std::string s);

}  // namespace chimera::app
