// SPDX-License-Identifier: GPL-3.0-or-later
// `chimera serve --repo DIR`: the studio web application over one repository.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "server/animate_api.hpp"
#include "server/request_gate.hpp"
#include "server/studio.hpp"

namespace chimera::app {

namespace fs = std::filesystem;

int run_serve(const ServeArgs& a) {
  studio::StudioOptions o;
  o.repo = a.repo;
  o.host = a.host;
  o.port = a.port;
  if (a.max_upload_mb > 0) o.max_upload_bytes = static_cast<std::size_t>(a.max_upload_mb) << 20;
  if (a.workers > 0) o.workers = a.workers;
  o.max_triangles = a.max_triangles;
  o.jobs.timeout_s = a.job_timeout;
  o.jobs.max_queued = a.max_queued;
  o.jobs.keep_hours = a.keep_hours;
  o.allow_hosts = a.allow_hosts;
  o.token = a.token == "auto" ? studio::generate_token() : a.token;
  if (!o.token.empty() && o.token.size() < 16)
    return report(Error{ErrorKind::BadInput, "--token", "a token needs at least 16 characters (or use --token auto)"});
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  o.web = studio::find_web_dir(a.web, exe);
  o.data = studio::find_data_dir(a.data);
  if (o.web.empty())
    return report(Error{ErrorKind::BadInput, a.web.empty() ? std::string("web") : a.web,
                        "no studio front end found (index.html); use --web DIR"});
  o.on_listening = [&](const std::string& url, int port) {
    // The address to open: with a token, the page keeps it in a cookie for its API requests.
    const std::string open = o.token.empty() ? url : url + "?token=" + o.token;
    if (a.json) {
      nlohmann::json j = {{"url", open}, {"host", a.host}, {"port", port},
                          {"repo", fs::absolute(a.repo).string()}, {"web", o.web.string()}};
      if (!o.token.empty()) j["token"] = o.token;
      std::cout << j.dump() << std::endl;
    } else {
      std::cout << "chimera studio: " << open << "  (repository " << a.repo << "; Ctrl-C stops)" << std::endl;
    }
  };
  Status s = studio::run_studio(o);
  if (!s) return report(s.error());
  return kExitOk;
}

}  // namespace chimera::app
