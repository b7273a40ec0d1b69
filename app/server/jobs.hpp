// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Long studio operations (ingest now; evolve, animate and fabricate later) as jobs on a small
// worker pool. A job reports progress 0..1 and a step name, and is cancelled cooperatively: the
// job function checks JobContext::check_cancel() between its steps. Every state change is written
// atomically to DIR/studio/jobs/ID.json, so a page reload (or a restarted server) still finds the
// job; a job that was queued or running when the server stopped comes back as "interrupted".
#include <atomic>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "chimera/core/status.hpp"

namespace chimera::studio {

enum class JobState { Queued, Running, Done, Failed, Cancelled, Interrupted };
const char* to_string(JobState s);
inline bool finished(JobState s) { return s != JobState::Queued && s != JobState::Running; }

// Thrown by JobContext::check_cancel; the runner turns it into the Cancelled state.
struct JobCancelled : std::exception {
  const char* what() const noexcept override { return "cancelled"; }
};

class JobContext {
 public:
  JobContext(std::function<void(double, const std::string&)> report, const std::atomic<bool>* cancel)
      : report_(std::move(report)), cancel_(cancel) {}
  // progress in [0, 1] (clamped, never decreasing), step: what runs now.
  void progress(double fraction, const std::string& step) const { report_(fraction, step); }
  bool cancel_requested() const { return cancel_->load(); }
  void check_cancel() const {
    if (cancel_requested()) throw JobCancelled();
  }

 private:
  std::function<void(double, const std::string&)> report_;
  const std::atomic<bool>* cancel_;
};

// A job's work: returns its result object or an error (BadInput: the user's data; Internal: ours).
using JobFn = std::function<Result<nlohmann::json>(const JobContext&)>;

class JobManager {
 public:
  // state_dir: where ID.json files go (created). workers: threads running jobs.
  JobManager(std::filesystem::path state_dir, int workers);
  ~JobManager();  // requests cancel of every unfinished job and joins the workers
  JobManager(const JobManager&) = delete;
  JobManager& operator=(const JobManager&) = delete;

  // Queues fn; returns the new job's id (16 lower-case hex digits). on_finish (cleanup of uploaded
  // files and the like) runs once the job's outcome is known, before its final state is visible.
  std::string submit(const std::string& kind, nlohmann::json params, JobFn fn,
                     std::function<void()> on_finish = {});
  // The job as JSON (id, kind, params, state, progress, step, result, error, times); nullopt if unknown.
  std::optional<nlohmann::json> get(const std::string& id) const;
  // Every job, newest first.
  nlohmann::json list() const;

  enum class CancelOutcome { NotFound, AlreadyFinished, Requested };
  CancelOutcome cancel(const std::string& id);

  static bool valid_id(const std::string& id);

 private:
  struct Job;
  void worker();
  void run(const std::shared_ptr<Job>& job);
  void persist(const Job& job) const;  // caller holds mu_
  nlohmann::json to_json(const Job& job) const;

  std::filesystem::path dir_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::map<std::string, std::shared_ptr<Job>> jobs_;
  std::deque<std::shared_ptr<Job>> queue_;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace chimera::studio
