// SPDX-License-Identifier: GPL-3.0-or-later
#include "session_api.hpp"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <string>
#include <vector>

#include "chimera/core/file.hpp"
#include "chimera/repo/repository.hpp"

namespace chimera::studio {

namespace fs = std::filesystem;
using nlohmann::json;

SessionApi::SessionApi(const fs::path& studio_dir, std::mutex& repo_mu, repo::Repository& repository)
    : file_(studio_dir / "session.json"), repo_mu_(repo_mu), repository_(repository) {}

json SessionApi::read() const {
  json s = {{"selected", json::array()}};
  std::ifstream in(file_);
  if (in) {
    json j = json::parse(in, nullptr, false);
    if (j.is_object() && j.contains("selected") && j["selected"].is_array()) s = j;
  }
  return s;
}

ApiReply SessionApi::get() {
  std::lock_guard<std::mutex> lock(mu_);
  return {200, read(), {}, {}};
}

ApiReply SessionApi::put(const json& body) {
  if (!body.is_object() || !body.contains("selected") || !body["selected"].is_array())
    return api::error(400, "session needs \"selected\": an array of entry names");
  std::vector<std::string> selected;
  {
    std::lock_guard<std::mutex> lock(repo_mu_);
    for (const json& n : body["selected"]) {
      if (!n.is_string() || !repo::Repository::valid_name(n.get<std::string>()))
        return api::error(400, "\"selected\" holds something that is not an entry name");
      auto rec = repository_.find(n.get<std::string>());
      if (!rec) return api::error(rec.error().kind == ErrorKind::BadInput ? 400 : 500, rec.error().what());
      if (!*rec) return api::error(404, "no entry '" + n.get<std::string>() + "' in the repository");
      if (std::find(selected.begin(), selected.end(), n.get<std::string>()) == selected.end())
        selected.push_back(n.get<std::string>());
    }
  }
  std::lock_guard<std::mutex> lock(mu_);
  json s = read();
  s["selected"] = selected;
  s["updated"] = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  if (Status st = write_file_atomic(file_, s.dump(1) + "\n"); !st) return api::error(500, st.error().what());
  return {200, s, {}, {}};
}

}  // namespace chimera::studio
