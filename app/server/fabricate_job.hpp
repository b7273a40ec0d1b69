// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The studio's fabricate job: the request body checked against the model, and the job itself,
// which runs the same fabricate_model and write_fabrication as `chimera fabricate`.
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "../fabricate_output.hpp"
#include "chimera/core/model.hpp"
#include "chimera/core/status.hpp"
#include "jobs.hpp"

namespace chimera::studio {

struct FabricateRequest {
  std::string name;  // repository entry
  FabricateOptions options;
  PoseSet poses;
  nlohmann::json params;  // what the job records: the request as understood
};

// body: {name, clip?|poses?, pose_count?, height_mm?, clearance_mm?, joints?: {NAME: ball|hinge},
// keep?: [NAME], pins?: {NAME: [[x,y,z],...]}, drop_poses?: [K]} (docs/STUDIO.md). The model is
// the entry's; every joint name is checked against its skeleton. BadInput names what is wrong.
Result<FabricateRequest> parse_fabricate_request(const nlohmann::json& body, const RiggedModel& model);

// Runs the fabrication, reporting progress and stopping at the next step once cancelled, and
// writes the files into out_dir (with the entry's glb copied in as NAME.glb). The result is
// {name, report, files: {print_3mf, report, glb, pieces: [...], poses: [...]}} with URLs under
// url_prefix ("/api/fabrication/ID/").
Result<nlohmann::json> run_fabricate_job(const JobContext& ctx, const RiggedModel& model, const FabricateRequest& rq,
                                         const std::filesystem::path& glb, const std::filesystem::path& out_dir,
                                         const std::string& url_prefix);

}  // namespace chimera::studio
