// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// GET/PUT /api/session: the repository view's picked initial set, in DIR/studio/session.json
// (written atomically, writes serialized). No cpp-httplib here.
#include <filesystem>
#include <mutex>

#include <nlohmann/json.hpp>

#include "api_reply.hpp"

namespace chimera::repo {
class Repository;
}

namespace chimera::studio {

class SessionApi {
 public:
  // repo_mu guards `repository` (shared with the rest of the studio).
  SessionApi(const std::filesystem::path& studio_dir, std::mutex& repo_mu, repo::Repository& repository);
  ApiReply get();
  // body: the request's JSON (io::parse_json_body's result, or null for an empty body).
  ApiReply put(const nlohmann::json& body);

 private:
  nlohmann::json read() const;
  std::filesystem::path file_;
  std::mutex& repo_mu_;
  repo::Repository& repository_;
  std::mutex mu_;
};

}  // namespace chimera::studio
