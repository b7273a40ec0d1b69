// SPDX-License-Identifier: GPL-3.0-or-later
#include "jobs.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#include "chimera/core/file.hpp"

namespace chimera::studio {

namespace fs = std::filesystem;
using nlohmann::json;

const char* to_string(JobState s) {
  switch (s) {
    case JobState::Queued: return "queued";
    case JobState::Running: return "running";
    case JobState::Done: return "done";
    case JobState::Failed: return "failed";
    case JobState::Cancelled: return "cancelled";
    case JobState::Interrupted: return "interrupted";
  }
  return "unknown";
}

namespace {

std::optional<JobState> parse_state(const std::string& s) {
  for (JobState st : {JobState::Queued, JobState::Running, JobState::Done, JobState::Failed, JobState::Cancelled,
                      JobState::Interrupted})
    if (s == to_string(st)) return st;
  return std::nullopt;
}

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

std::string random_id() {
  static std::mutex mu;
  static std::mt19937_64 rng{std::random_device{}()};
  std::lock_guard<std::mutex> lock(mu);
  std::ostringstream s;
  s << std::hex;
  const std::uint64_t v = rng();
  for (int i = 15; i >= 0; --i) s << ((v >> (4 * i)) & 0xf);
  return s.str();
}

}  // namespace

struct JobManager::Job {
  std::string id, kind;
  json params = json::object();
  JobState state = JobState::Queued;
  double progress = 0.0;
  std::string step;
  json result;  // null until done
  std::optional<Error> error;
  double created = 0, started = 0, ended = 0;
  std::atomic<bool> cancel{false};
  bool timed_out = false;  // the cancel came from the time limit: the job ends failed, not cancelled
  JobPaths paths;
  JobFn fn;
  std::function<void()> on_finish;
};

namespace {

json strings_json(const std::vector<std::string>& v) { return json(v); }

std::vector<std::string> strings_of(const json& j, const char* key) {
  std::vector<std::string> out;
  if (j.contains(key) && j[key].is_array())
    for (const auto& v : j[key])
      if (v.is_string()) out.push_back(v.get<std::string>());
  return out;
}

}  // namespace

bool JobManager::valid_id(const std::string& id) {
  return id.size() == 16 && std::all_of(id.begin(), id.end(), [](char c) {
           return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
         });
}

JobManager::JobManager(fs::path studio_dir, int workers, JobLimits limits)
    : root_(std::move(studio_dir)), dir_(root_ / "jobs"), limits_(limits) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  // Jobs of an earlier run: finished ones are shown as they were; unfinished ones cannot resume
  // (their worker is gone), so they become "interrupted".
  for (const auto& e : fs::directory_iterator(dir_, ec)) {
    const std::string stem = e.path().stem().string();
    if (e.path().extension() != ".json" || !valid_id(stem)) continue;
    try {
      std::ifstream in(e.path());
      const json j = json::parse(in);
      auto job = std::make_shared<Job>();
      job->id = stem;
      job->kind = j.value("kind", "");
      job->params = j.value("params", json::object());
      job->state = parse_state(j.value("state", "")).value_or(JobState::Interrupted);
      job->progress = j.value("progress", 0.0);
      job->step = j.value("step", "");
      job->result = j.value("result", json());
      if (j.contains("error") && j["error"].is_object()) {
        const std::string kind = j["error"].value("kind", "bad_input");
        job->error = Error{kind == "bad_input" ? ErrorKind::BadInput : ErrorKind::Internal, j["error"].value("file", ""),
                           j["error"].value("message", "")};
        job->timed_out = kind == "timeout";
      }
      job->paths.temp = strings_of(j, "temp");
      job->paths.output = strings_of(j, "output");
      job->created = j.value("created", 0.0);
      job->started = j.value("started", 0.0);
      job->ended = j.value("ended", 0.0);
      if (!finished(job->state)) {
        // Killed while it waited or ran: what it was writing is partial.
        remove_paths(job->paths.temp);
        remove_paths(job->paths.output);
        job->state = JobState::Interrupted;
        job->ended = now_seconds();
        persist(*job);
      }
      jobs_[stem] = job;
    } catch (const std::exception&) {
      // An unreadable job file (a crash mid-rename cannot produce one; a user edit can) is skipped.
    }
  }
  for (int i = 0; i < std::max(1, workers); ++i) threads_.emplace_back([this] { worker(); });
  watchdog_ = std::thread([this] { watchdog(); });
}

JobManager::~JobManager() {
  if (!joined_) shutdown(std::chrono::steady_clock::time_point::max());
}

bool JobManager::shutdown(std::chrono::steady_clock::time_point deadline) {
  std::vector<std::shared_ptr<Job>> queued;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (joined_) return true;
    stopping_ = true;
    for (auto& [id, job] : jobs_) {
      if (finished(job->state)) continue;
      job->cancel = true;
      if (job->state == JobState::Queued) queued.push_back(job);
    }
    queue_.clear();
  }
  cv_.notify_all();
  stop_cv_.notify_all();
  // Jobs that never started end here, as a cancel of a queued job does.
  for (const auto& job : queued) {
    std::function<void()> cleanup;
    {
      std::lock_guard<std::mutex> lock(mu_);
      cleanup = std::move(job->on_finish);
      job->on_finish = nullptr;
    }
    end_unstarted(job, cleanup);
  }
  {
    std::unique_lock<std::mutex> lock(mu_);
    auto idle = [&] { return running_ == 0; };
    if (deadline == std::chrono::steady_clock::time_point::max()) idle_cv_.wait(lock, idle);
    else if (!idle_cv_.wait_until(lock, deadline, idle)) return false;
  }
  for (auto& t : threads_) t.join();
  watchdog_.join();
  joined_ = true;
  return true;
}

void JobManager::abandon_running() {
  std::lock_guard<std::mutex> lock(mu_);
  for (auto& [id, job] : jobs_) {
    if (job->state != JobState::Running) continue;
    remove_paths(job->paths.temp);
    remove_paths(job->paths.output);
    job->state = JobState::Interrupted;
    job->ended = now_seconds();
    persist(*job);
  }
}

std::optional<std::string> JobManager::submit(const std::string& kind, json params, JobFn fn,
                                              std::function<void()> on_finish, JobPathsFn paths) {
  auto job = std::make_shared<Job>();
  job->kind = kind;
  job->params = std::move(params);
  job->fn = std::move(fn);
  job->on_finish = std::move(on_finish);
  job->created = now_seconds();
  {
    std::lock_guard<std::mutex> lock(mu_);
    const auto waiting = std::count_if(queue_.begin(), queue_.end(), [](const auto& j) {
      return j->state == JobState::Queued && !j->cancel;
    });
    if (stopping_ || waiting >= limits_.max_queued) return std::nullopt;
    do job->id = random_id();
    while (jobs_.count(job->id));
    if (paths) job->paths = paths(job->id);
    jobs_[job->id] = job;
    queue_.push_back(job);
    persist(*job);
  }
  cv_.notify_one();
  return job->id;
}

std::optional<json> JobManager::get(const std::string& id) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = jobs_.find(id);
  if (it == jobs_.end()) return std::nullopt;
  return to_json(*it->second);
}

json JobManager::list() const {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<const Job*> all;
  for (const auto& [id, job] : jobs_) all.push_back(job.get());
  std::sort(all.begin(), all.end(), [](const Job* a, const Job* b) { return a->created > b->created; });
  json out = json::array();
  for (const Job* j : all) out.push_back(to_json(*j));
  return out;
}

JobManager::CancelOutcome JobManager::cancel(const std::string& id) {
  std::shared_ptr<Job> job;
  std::function<void()> cleanup;
  {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = jobs_.find(id);
    if (it == jobs_.end()) return CancelOutcome::NotFound;
    job = it->second;
    if (finished(job->state) || job->cancel) return job->cancel && !finished(job->state) ? CancelOutcome::Requested
                                                                                       : CancelOutcome::AlreadyFinished;
    job->cancel = true;
    if (job->state != JobState::Queued) return CancelOutcome::Requested;
    // Never started: the worker that dequeues it skips it (the cancel flag), so it ends here.
    cleanup = std::move(job->on_finish);
    job->on_finish = nullptr;
  }
  end_unstarted(job, cleanup);
  return CancelOutcome::Requested;
}

void JobManager::end_unstarted(const std::shared_ptr<Job>& job, const std::function<void()>& cleanup) {
  // Cleanup first, so that a client that sees the final state also sees its effects.
  if (cleanup) cleanup();
  remove_paths(job->paths.temp);
  remove_paths(job->paths.output);
  std::lock_guard<std::mutex> lock(mu_);
  job->state = JobState::Cancelled;
  job->ended = now_seconds();
  job->fn = nullptr;
  persist(*job);
}

void JobManager::worker() {
  for (;;) {
    std::shared_ptr<Job> job;
    {
      std::unique_lock<std::mutex> lock(mu_);
      cv_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      if (stopping_) return;
      job = queue_.front();
      queue_.pop_front();
      if (job->cancel || job->state != JobState::Queued) continue;  // cancel() finishes it
      job->state = JobState::Running;
      job->started = now_seconds();
      ++running_;
      persist(*job);
    }
    run(job);
    {
      std::lock_guard<std::mutex> lock(mu_);
      --running_;
    }
    idle_cv_.notify_all();
  }
}

// Cancels jobs past the time limit (checked 5 times a second) and prunes the history hourly.
void JobManager::watchdog() {
  auto last_prune = std::chrono::steady_clock::now();
  std::unique_lock<std::mutex> lock(mu_);
  while (!stop_cv_.wait_for(lock, std::chrono::milliseconds(200), [&] { return stopping_; })) {
    const double now = now_seconds();
    for (auto& [id, job] : jobs_)
      if (job->state == JobState::Running && limits_.timeout_s > 0 && !job->cancel &&
          now - job->started > limits_.timeout_s) {
        job->timed_out = true;
        job->cancel = true;
      }
    if (std::chrono::steady_clock::now() - last_prune > std::chrono::hours(1)) {
      last_prune = std::chrono::steady_clock::now();
      lock.unlock();
      prune_history();
      lock.lock();
    }
  }
}

void JobManager::prune_history() {
  if (limits_.keep_hours <= 0) return;
  const double before = now_seconds() - limits_.keep_hours * 3600.0;
  std::vector<std::shared_ptr<Job>> old;
  {
    std::lock_guard<std::mutex> lock(mu_);
    for (auto it = jobs_.begin(); it != jobs_.end();) {
      if (finished(it->second->state) && it->second->ended < before) {
        old.push_back(it->second);
        it = jobs_.erase(it);
      } else {
        ++it;
      }
    }
  }
  std::function<bool(const std::string&)> keep;
  {
    std::lock_guard<std::mutex> lock(mu_);
    keep = keep_;
  }
  for (const auto& job : old) {
    std::vector<std::string> out;
    for (const auto& p : job->paths.output)
      if (!keep || !keep(p)) out.push_back(p);
    remove_paths(out);
    std::error_code ec;
    fs::remove(dir_ / (job->id + ".json"), ec);
  }
}

void JobManager::keep_when(std::function<bool(const std::string&)> keep) {
  std::lock_guard<std::mutex> lock(mu_);
  keep_ = std::move(keep);
}

// Paths from a job file may have been edited by hand: only plain relative paths under the studio
// directory are removed, never a link's target.
void JobManager::remove_paths(const std::vector<std::string>& rel) const {
  for (const std::string& r : rel) {
    const fs::path p(r);
    bool plain = !r.empty() && p.is_relative();
    for (const auto& part : p) plain = plain && part != ".." && part != "." && !part.empty();
    if (!plain) continue;
    std::error_code ec;
    fs::remove_all(root_ / p, ec);
  }
}

void JobManager::run(const std::shared_ptr<Job>& job) {
  JobContext ctx(
      [this, job](double f, const std::string& step) {
        std::lock_guard<std::mutex> lock(mu_);
        job->progress = std::max(job->progress, std::clamp(f, 0.0, 1.0));
        if (step != job->step) {
          job->step = step;
          persist(*job);  // on step changes only: a progress file per percent would be noise
        }
      },
      &job->cancel);
  std::optional<Result<json>> r;
  bool cancelled = false;
  try {
    r.emplace(job->fn(ctx));
  } catch (const JobCancelled&) {
    cancelled = true;
  } catch (const std::exception& e) {
    r.emplace(internal_error("", std::string("internal failure: ") + e.what()));
  }
  // Cleanup before the final state, so that a client that sees the state also sees its effects.
  if (job->on_finish) job->on_finish();
  remove_paths(job->paths.temp);
  const bool done = !cancelled && r && r->ok();
  if (!done) remove_paths(job->paths.output);
  {
    std::lock_guard<std::mutex> lock(mu_);
    // A failure after a cancel request is the cancel taking effect (a step noticed it and gave up).
    if ((cancelled || (job->cancel && !done)) && job->timed_out) {
      job->state = JobState::Failed;
      job->error = internal_error("", "stopped at the job time limit of " + std::to_string(std::lround(limits_.timeout_s)) +
                                          " s (chimera serve --job-timeout)");
    } else if (cancelled || (job->cancel && !done)) {
      job->state = JobState::Cancelled;
    } else if (r->ok()) {
      job->state = JobState::Done;
      job->progress = 1.0;
      job->result = std::move(r->value());
    } else {
      job->state = JobState::Failed;
      job->error = r->error();
    }
    job->ended = now_seconds();
    job->fn = nullptr;
    job->on_finish = nullptr;
    persist(*job);
  }
}

json JobManager::to_json(const Job& j) const {
  json o = {{"id", j.id},           {"kind", j.kind},       {"params", j.params},
            {"state", to_string(j.state)}, {"progress", j.progress}, {"step", j.step},
            {"result", j.result},   {"created", j.created}, {"started", j.started},
            {"ended", j.ended}};
  if (j.error)
    o["error"] = {{"kind", j.timed_out ? "timeout" : j.error->kind == ErrorKind::Internal ? "internal" : "bad_input"},
                  {"file", j.error->file},
                  {"message", j.error->message}};
  else
    o["error"] = nullptr;
  return o;
}

void JobManager::persist(const Job& job) const {
  // Best effort: a full disk must not take the server down; the in-memory state stays right.
  json j = to_json(job);
  j["temp"] = strings_json(job.paths.temp);
  j["output"] = strings_json(job.paths.output);
  (void)write_file_atomic(dir_ / (job.id + ".json"), j.dump(1) + "\n");
}

}  // namespace chimera::studio
