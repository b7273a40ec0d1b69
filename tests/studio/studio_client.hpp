// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The JSON side of the studio API tests: a client for a running `chimera serve`, GET as JSON, and
// waiting for a job to finish (header-only; shared by every tests/studio/*_api.cpp fixture).
#include <chrono>
#include <filesystem>
#include <string>
#include <thread>

#include <httplib.h>
#include <nlohmann/json.hpp>

#ifndef CHIMERA_TEST_SLOWDOWN
#define CHIMERA_TEST_SLOWDOWN 1
#endif

namespace chimera::test {

// The bundled data and the studio's web folder.
inline const std::filesystem::path kData = CHIMERA_DATA_DIR;
inline const std::filesystem::path kWeb = std::filesystem::path(CHIMERA_TEST_DIR) / ".." / "web";

// How much slower this build runs than a release one (4 under the sanitizers): every time limit
// below is multiplied by it.
constexpr int kSlowdown = CHIMERA_TEST_SLOWDOWN;

inline httplib::Client studio_client(int port, int read_timeout_s = 120) {
  httplib::Client c("127.0.0.1", port);
  c.set_read_timeout(read_timeout_s * kSlowdown, 0);
  return c;
}

// The body parsed as JSON; a discarded value when it is not JSON, null when the request failed.
inline nlohmann::json studio_get_json(int port, const std::string& path) {
  auto r = studio_client(port).Get(path.c_str());
  return r ? nlohmann::json::parse(r->body, nullptr, false) : nlohmann::json();
}

// Polls GET /api/jobs/ID until the job is neither queued nor running, or timeout_s passed; the
// job's last state.
inline nlohmann::json studio_wait_job(int port, const std::string& id, double timeout_s) {
  const auto t0 = std::chrono::steady_clock::now();
  for (;;) {
    nlohmann::json j = studio_get_json(port, "/api/jobs/" + id);
    if (!j.is_object() || (j["state"] != "queued" && j["state"] != "running")) return j;
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > timeout_s * kSlowdown) return j;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

}  // namespace chimera::test
