#pragma once
// Background jobs: work too long for one request (a where-it-works map takes seconds to
// minutes) runs here, one job at a time on its own thread, holding one CPU slot so the
// interactive requests keep the others. A job is posted (202 with its URL), polled for its
// progress, cancelled (what is done is kept) and its result fetched; the last few finished
// jobs are kept for that, the oldest forgotten first.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>

#include "cpu_slots.h"

namespace funnelras::http {

/// What a job's work is handed: the flag to stop on, and where to report its progress.
struct JobControl {
  const std::atomic<bool>& cancel;
  std::function<void(std::size_t done, std::size_t total)> progress;
};

/// The work: returns the result's text (JSON already written).
using JobWork = std::function<std::string(JobControl&)>;

class JobStore {
 public:
  /// `queued` jobs may wait behind the running one; `kept` finished ones are remembered.
  JobStore(CpuSlots& cpu, std::size_t queued = 4, std::size_t kept = 16);
  ~JobStore();
  JobStore(const JobStore&) = delete;
  JobStore& operator=(const JobStore&) = delete;

  /// Queues `work` of `kind` with `total` units to do; its id, or nothing when the queue is
  /// full (or the store is stopping).
  std::optional<std::string> Submit(std::string kind, std::size_t total, JobWork work);
  /// The job's state as GET /api/v1/jobs/{id} answers it, or nothing for an unknown id.
  std::optional<nlohmann::json> Status(const std::string& id) const;
  enum class Fetch { kUnknown, kNotFinished, kFailed, kReady };
  /// The result of a finished (done or cancelled) job.
  Fetch Result(const std::string& id, std::string* text) const;
  /// Asks the job to stop (a queued one never starts). False for an unknown id.
  bool Cancel(const std::string& id);
  /// Cancels every job and joins the worker; later submissions are refused.
  void Stop();
  /// Counters for /api/v1/health.
  nlohmann::json Stats() const;

 private:
  struct Job {
    std::string id, kind;
    std::string state = "queued";  // queued | running | done | cancelled | failed
    std::size_t done = 0, total = 0;
    std::chrono::steady_clock::time_point submitted, started, finished;
    std::atomic<bool> cancel{false};
    JobWork work;
    std::string result, error;
  };
  void Work();
  nlohmann::json Describe(const Job& job) const;

  CpuSlots& cpu_;
  const std::size_t queued_limit_, kept_limit_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::map<std::string, std::shared_ptr<Job>> jobs_;
  std::deque<std::shared_ptr<Job>> queue_;
  std::deque<std::string> finished_;  // oldest first
  std::uint64_t next_ = 1;
  std::size_t submitted_ = 0, refused_ = 0;
  bool stopping_ = false;
  std::thread worker_;
};

}  // namespace funnelras::http
