// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The studio's evolution API (docs/STUDIO.md): evolve jobs over the repository's entries, the
// current run's generations, suggestions and lineage, the user's selection, and the suggestion
// files. The runs are `chimera evolve` run directories written by the same code
// (app/evolve_run.hpp), kept under DIR/studio/evolution/:
//   runs/RUN/          one run directory per finished evolve job, never changed afterwards: a
//                      continue clones its base (hard links) and evolves the clone
//   current.json       {"run": RUN}: the run the view shows, replaced atomically
//   selection.json     {"run": RUN, "selected": [ids]}: the picks in that run
// So two tabs evolving at once each get a run of their own, and the pointer names whichever
// finished last; nothing is written in place. A cancelled or failed job leaves no run behind.
// This file does not include cpp-httplib: studio.cpp turns its replies into responses.
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace chimera::repo {
class Repository;
}

#include "api_reply.hpp"

namespace chimera::studio {

class JobManager;


class EvolutionApi {
 public:
  // studio_dir: DIR/studio. repo_mu guards `repository` (shared with the rest of the studio).
  EvolutionApi(std::filesystem::path studio_dir, JobManager& jobs, std::mutex& repo_mu, repo::Repository& repository);

  // Answers /api/evolve and /api/evolution/...; nullopt for any other path. seg: the path's
  // segments ("api", ...); raw_target: the request target before decoding (traversal checks);
  // body: the request's JSON as io::parse_json_body read it (null for an empty body).
  std::optional<ApiReply> handle(const std::string& method, const std::vector<std::string>& seg,
                                 const std::string& raw_target, const nlohmann::json& body);

  // The glb of shape `id` of the current run (the reply's file) and, in *name, the shape's name;
  // otherwise an error reply: 409 with no run, 404 for a shape the run does not have.
  ApiReply current_shape_glb(int id, const std::string& raw_target, std::string* name);

 private:
  ApiReply post_evolve(const nlohmann::json& body);
  ApiReply get_evolution();
  ApiReply put_selection(const nlohmann::json& body);
  ApiReply get_file(const std::string& run, const std::string& leaf, const std::string& raw_target);

  std::string current_run();
  void set_current(const std::string& run);
  std::vector<int> selection_for(const std::string& run);

  std::filesystem::path dir_, runs_;
  JobManager& jobs_;
  std::mutex& repo_mu_;
  repo::Repository& repository_;
  std::mutex mu_;  // current.json and selection.json
};

}  // namespace chimera::studio
