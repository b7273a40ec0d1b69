// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The studio's motion API (docs/STUDIO.md): POST /api/animate gives a repository entry or a
// suggestion of the current evolution run a gait, a wing flap, a survey or a retargeted BVH, as
// a job of kind "animate" that writes DIR/studio/animation/ID/NAME.glb with the new clip first;
// GET /api/animation/ID/FILE serves it. GET /api/bvh lists the motions on offer (the bundled
// data/**.bvh and the uploads in DIR/studio/bvh/), POST /api/bvh adds one. The clip comes from
// app/animate_run.cpp, the code `chimera animate` runs. This file does not include cpp-httplib:
// studio.cpp sends its replies (and parses the multipart upload).
#include <cstdint>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "evolve_api.hpp"

namespace chimera::repo {
class Repository;
}

namespace chimera::studio {

class JobManager;

// Where the bundled motions are: `given` (--data) when not empty, else $CHIMERA_DATA_DIR, else
// the build's data/ (CHIMERA_DATA_DIR at compile time). May name a missing directory: then the
// studio offers only uploaded motions.
std::filesystem::path find_data_dir(const std::string& given);

class AnimateApi {
 public:
  // studio_dir: DIR/studio; repo_dir: DIR (canonical); data_dir: see find_data_dir. repo_mu
  // guards `repository`, as for the rest of the studio.
  AnimateApi(std::filesystem::path studio_dir, std::filesystem::path repo_dir, std::filesystem::path data_dir,
             JobManager& jobs, std::mutex& repo_mu, repo::Repository& repository, EvolutionApi& evolution);

  // Answers /api/animate, GET /api/bvh and /api/animation/...; nullopt for any other path.
  std::optional<ApiReply> handle(const std::string& method, const std::vector<std::string>& seg,
                                 const std::string& raw_target, const nlohmann::json& body);

  // POST /api/bvh: stores `content` as DIR/studio/bvh/FILE once io::load_model reads it as a BVH
  // with motion. filename: already reduced to a safe last component; given: as the client sent it.
  ApiReply upload_bvh(const std::string& filename, const std::string& given, const std::string& content);

 private:
  struct Motion {
    std::string name;  // what requests name it by: "mocap_cmu_131/131_01.bvh", "uploaded/FILE.bvh"
    std::string source;  // bundled | uploaded
    std::filesystem::path root, rel;  // the file is root/rel
  };
  std::vector<Motion> motions();
  nlohmann::json describe(const Motion& m);
  ApiReply post_animate(const nlohmann::json& body, const std::string& raw_target);
  ApiReply get_file(const std::string& id, const std::string& leaf, const std::string& raw_target);

  std::filesystem::path studio_dir_, out_dir_, bvh_dir_, repo_dir_, data_dir_;
  JobManager& jobs_;
  std::mutex& repo_mu_;
  repo::Repository& repository_;
  EvolutionApi& evolution_;
  std::mutex mu_;  // bvh_dir_ and the cache
  // path -> (size, mtime, {duration_s, joints}): a motion is read once per version.
  std::map<std::string, std::pair<std::pair<std::uintmax_t, long long>, nlohmann::json>> cache_;
};

}  // namespace chimera::studio
