// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// What a studio endpoint answers (studio.cpp sends it; the stage APIs build it without httplib),
// the error replies every endpoint shares, and the random ids of jobs, runs and uploads.
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <random>
#include <string>

#include <nlohmann/json.hpp>

namespace chimera::studio {

struct ApiReply {
  int status = 200;
  nlohmann::json body;          // the JSON answer (errors: {"error", "status"})
  std::filesystem::path file;   // when set: send this file instead (a glb or png of a run)
  std::string allow;            // for 405: the allowed methods
};

namespace api {

inline ApiReply error(int status, const std::string& message) {
  return {status, {{"error", message}, {"status", status}}, {}, {}};
}

// The 429 of every route that queues a job once JobLimits::max_queued jobs wait.
inline constexpr const char* kQueueFull =
    "the job queue is full (chimera serve --max-queued): try again when a job has finished";

inline ApiReply not_allowed(const std::string& method, const std::string& path, const std::string& allow) {
  ApiReply r = error(405, method + " is not allowed on " + path + " (use " + allow + ")");
  r.allow = allow;
  return r;
}

// 16 lower-case hex digits from one process-wide generator (thread-safe).
inline std::string random_token() {
  static std::mutex mu;
  static std::mt19937_64 rng{std::random_device{}()};
  std::lock_guard<std::mutex> lock(mu);
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(rng()));
  return buf;
}

}  // namespace api
}  // namespace chimera::studio
