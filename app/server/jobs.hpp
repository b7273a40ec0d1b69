// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Long studio operations (ingest, evolve, animate, fabricate) as jobs on a small
// worker pool. A job reports progress 0..1 and a step name, and is cancelled cooperatively: the
// job function checks JobContext::check_cancel() between its steps. Every state change is written
// atomically to DIR/studio/jobs/ID.json, so a page reload (or a restarted server) still finds the
// job; a job that was queued or running when the server stopped comes back as "interrupted".
// The manager also holds the studio's limits on jobs (JobLimits): a bounded queue, a time limit
// per job and a bounded history, and it removes each job's temporary files however it ends.
#include <atomic>
#include <chrono>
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

// Defaults of `chimera serve --max-queued`, `--job-timeout` and `--keep-hours` (docs/HARDENING.md).
struct JobLimits {
  // Jobs waiting for a worker; submit refuses more (HTTP 429). Each waiting ingest holds its upload
  // on disk and each fabricate or animate its model in memory, so the queue must not grow unbounded.
  int max_queued = 8;
  // A running job is cancelled once it has run this long (0: no limit). The slowest real job, an
  // ingest of a 2M-triangle mesh needing repair, takes about 8 min of CPU (docs/HARDENING.md).
  double timeout_s = 600;
  // Finished jobs older than this (by their end) are removed with their files, at start and hourly
  // (0: kept forever). A day keeps yesterday's results and bounds what a long-running studio holds.
  double keep_hours = 24;
};

// Files a job owns, relative to the studio directory (DIR/studio), given the job's id.
struct JobPaths {
  // Removed when the job ends, however it ends (done, failed, cancelled, timed out, shut down),
  // and at the next start when the server was killed while the job ran.
  std::vector<std::string> temp;
  // The job's results: removed when it does not end done, and with its record after keep_hours.
  std::vector<std::string> output;
};
using JobPathsFn = std::function<JobPaths(const std::string& id)>;

class JobManager {
 public:
  // studio_dir: DIR/studio; ID.json files go to studio_dir/jobs (created), job paths are relative
  // to it. workers: threads running jobs.
  JobManager(std::filesystem::path studio_dir, int workers, JobLimits limits = {});
  ~JobManager();  // shutdown() without a deadline
  JobManager(const JobManager&) = delete;
  JobManager& operator=(const JobManager&) = delete;

  // Queues fn; returns the new job's id (16 lower-case hex digits), or nullopt (nothing queued,
  // on_finish not run) when max_queued jobs are already waiting or the manager is shutting down.
  // on_finish (cleanup of uploaded files and the like) and the removal of paths(id).temp run once
  // the job's outcome is known, before its final state is visible.
  std::optional<std::string> submit(const std::string& kind, nlohmann::json params, JobFn fn,
                                    std::function<void()> on_finish = {}, JobPathsFn paths = {});
  // The job as JSON (id, kind, params, state, progress, step, result, error, times); nullopt if unknown.
  std::optional<nlohmann::json> get(const std::string& id) const;
  // Every job, newest first.
  nlohmann::json list() const;

  enum class CancelOutcome { NotFound, AlreadyFinished, Requested };
  CancelOutcome cancel(const std::string& id);

  static bool valid_id(const std::string& id);
  const JobLimits& limits() const { return limits_; }

  // Stops taking jobs: queued ones end cancelled (their clean-up runs), running ones are asked to
  // cancel. Waits until they have ended or `deadline` passed; true when every worker is joined.
  bool shutdown(std::chrono::steady_clock::time_point deadline);
  // After shutdown() returned false, for a process that exits now: records the jobs still running
  // as interrupted and removes their temporary and partial files (their threads are never joined).
  void abandon_running();

  // Removes finished jobs that ended more than keep_hours ago, with their output files but those
  // keep(path) is true for (the evolution run the view shows). Hourly by itself; the owner calls
  // it once at start, after keep_when.
  void prune_history();
  void keep_when(std::function<bool(const std::string& rel)> keep);

 private:
  struct Job;
  void worker();
  void watchdog();
  void run(const std::shared_ptr<Job>& job);
  // A queued job cancelled before it started (by cancel() or shutdown()).
  void end_unstarted(const std::shared_ptr<Job>& job, const std::function<void()>& cleanup);
  void persist(const Job& job) const;  // caller holds mu_
  nlohmann::json to_json(const Job& job) const;
  void remove_paths(const std::vector<std::string>& rel) const;  // only under root_

  std::filesystem::path root_, dir_;
  JobLimits limits_;
  mutable std::mutex mu_;
  std::condition_variable cv_, idle_cv_, stop_cv_;  // work queued; a job ended; stopping
  std::map<std::string, std::shared_ptr<Job>> jobs_;
  std::deque<std::shared_ptr<Job>> queue_;
  int running_ = 0;
  bool stopping_ = false, joined_ = false;
  std::vector<std::thread> threads_;
  std::thread watchdog_;
  std::function<bool(const std::string&)> keep_;  // guarded by mu_
};

}  // namespace chimera::studio
