// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The studio: an HTTP server over one repository directory that serves the web front end (web/),
// three.js from web/node_modules, the repository's glb files and a JSON API under /api/
// (docs/STUDIO.md). Only this file's .cpp includes cpp-httplib.
#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "chimera/core/status.hpp"
#include "chimera/io/json_body.hpp"
#include "jobs.hpp"

namespace chimera::studio {

struct StudioOptions {
  std::filesystem::path repo;  // repository directory, created when missing
  std::filesystem::path web;   // directory with index.html, js/, css/ and node_modules/three
  std::filesystem::path data;  // bundled motions (data/**.bvh) the creature view offers; may be missing
  std::string host = "127.0.0.1";  // loopback; any other address needs a token
  int port = 8080;                 // 0: any free port
  // When set, every /api/ request must carry it (request_gate.hpp). Required off loopback.
  std::string token;
  // Host names clients may use besides loopback, the bound address and, bound to all addresses,
  // this machine's interface addresses and host name (serve --allow-host).
  std::vector<std::string> allow_hosts;
  // Every JSON route's body: size (413 past it) and nesting depth (400), io/json_body.hpp.
  io::JsonBodyLimits json_limits;
  // Uploads with more triangles are refused with 413 right after loading: the CLI's limit and
  // reason (app/cli.hpp IngestArgs::max_triangles, docs/HARDENING.md). 0: no limit.
  long max_triangles = 4'000'000;
  // Queue, time limit and history of jobs (jobs.hpp).
  JobLimits jobs;
  // SIGTERM: how long running jobs get to stop at a check before the process exits without them;
  // with the signal thread's 0.2 s tick and the repository lock's 0.5 s it stays under 5 s.
  int shutdown_grace_ms = 3000;
  // Larger than every bundled character (the biggest glb is ~10 MB) with room for scanned meshes;
  // the whole body is held in memory while it is validated.
  std::size_t max_upload_bytes = 64u << 20;
  // Ingest is CPU bound and single threaded per character; one worker keeps a laptop responsive.
  int workers = 1;
  // Called once the socket listens, with the URL and the bound port.
  std::function<void(const std::string& url, int port)> on_listening;
};

// Serves until SIGINT or SIGTERM. BadInput when the repository or web directory is unusable or
// the address cannot be bound.
Status run_studio(const StudioOptions& opts);

// Where the front end is: --web when given, else the build's web/ (CHIMERA_WEB_DIR), else web/
// or ../share/chimera/web beside the executable. Empty when none has index.html.
std::filesystem::path find_web_dir(const std::string& given, const std::filesystem::path& exe);

}  // namespace chimera::studio
