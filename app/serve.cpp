// SPDX-License-Identifier: GPL-3.0-or-later
// `chimera serve --repo DIR`: the studio web application over one repository.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "server/animate_api.hpp"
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
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  o.web = studio::find_web_dir(a.web, exe);
  o.data = studio::find_data_dir(a.data);
  if (o.web.empty())
    return report(Error{ErrorKind::BadInput, a.web.empty() ? std::string("web") : a.web,
                        "no studio front end found (index.html); use --web DIR"});
  const bool loopback = a.host == "127.0.0.1" || a.host == "::1" || a.host == "localhost";
  if (!loopback)
    std::fprintf(stderr, "chimera: warning: serving on %s: the studio has no authentication, anyone who can reach "
                 "this address can read and add repository entries\n", a.host.c_str());
  o.on_listening = [&](const std::string& url, int port) {
    if (a.json) {
      nlohmann::json j = {{"url", url}, {"host", a.host}, {"port", port},
                          {"repo", fs::absolute(a.repo).string()}, {"web", o.web.string()}};
      std::cout << j.dump() << std::endl;
    } else {
      std::cout << "chimera studio: " << url << "  (repository " << a.repo << "; Ctrl-C stops)" << std::endl;
    }
  };
  Status s = studio::run_studio(o);
  if (!s) return report(s.error());
  return kExitOk;
}

}  // namespace chimera::app
