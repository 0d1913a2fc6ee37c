#include "jobs.h"

#include <cstdio>
#include <exception>
#include <random>
#include <utility>

namespace funnelras::http {

using Json = nlohmann::json;

namespace {

// In the anonymous namespace, as connection_pool.cpp's and request_log.cpp's: one unity batch
// holds them together, and clang's -Wshadow flagged this one at namespace scope over theirs.
using Clock = std::chrono::steady_clock;

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

// Ids that a client cannot guess from another's: a counter and 64 random bits.
std::string MakeId(std::uint64_t counter) {
  static std::mt19937_64 random{std::random_device{}()};
  char text[40];
  std::snprintf(text, sizeof text, "%llu-%016llx", static_cast<unsigned long long>(counter),
                static_cast<unsigned long long>(random()));
  return text;
}

}  // namespace

JobStore::JobStore(CpuSlots& cpu, std::size_t queued, std::size_t kept)
    : cpu_(cpu), queued_limit_(queued), kept_limit_(kept), worker_([this] { Work(); }) {}

JobStore::~JobStore() { Stop(); }

std::optional<std::string> JobStore::Submit(std::string kind, std::size_t total, JobWork work) {
  std::lock_guard lock(mutex_);
  if (stopping_ || queue_.size() >= queued_limit_) {
    ++refused_;
    return std::nullopt;
  }
  auto job = std::make_shared<Job>();
  job->id = MakeId(next_++);
  job->kind = std::move(kind);
  job->total = total;
  job->submitted = Clock::now();
  job->work = std::move(work);
  jobs_[job->id] = job;
  queue_.push_back(job);
  ++submitted_;
  wake_.notify_one();
  return job->id;
}

Json JobStore::Describe(const Job& job) const {
  Json out = {{"id", job.id},
              {"kind", job.kind},
              {"state", job.state},
              {"done", job.done},
              {"total", job.total},
              {"url", "/api/v1/jobs/" + job.id}};
  const auto now = Clock::now();
  if (job.state != "queued") {
    const auto end = job.state == "running" ? now : job.finished;
    const double elapsed = Seconds(end - job.started);
    out["elapsed_s"] = elapsed;
    if (job.state == "running" && job.done > 0 && job.done < job.total) {
      out["eta_s"] = elapsed * static_cast<double>(job.total - job.done) / static_cast<double>(job.done);
    }
  }
  if (job.state == "done" || job.state == "cancelled") out["result_url"] = "/api/v1/jobs/" + job.id + "/result";
  if (job.state == "failed") out["error"] = job.error;
  return out;
}

std::optional<Json> JobStore::Status(const std::string& id) const {
  std::lock_guard lock(mutex_);
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) return std::nullopt;
  return Describe(*it->second);
}

JobStore::Fetch JobStore::Result(const std::string& id, std::string* text) const {
  std::lock_guard lock(mutex_);
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) return Fetch::kUnknown;
  const Job& job = *it->second;
  if (job.state == "failed") return Fetch::kFailed;
  if (job.state != "done" && job.state != "cancelled") return Fetch::kNotFinished;
  *text = job.result;
  return Fetch::kReady;
}

bool JobStore::Cancel(const std::string& id) {
  std::lock_guard lock(mutex_);
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) return false;
  Job& job = *it->second;
  job.cancel.store(true);
  if (job.state == "queued") {
    // Never started: finished now, with nothing done and nothing to fetch.
    std::erase(queue_, it->second);
    job.state = "failed";
    job.error = "cancelled before it started";
    job.finished = job.started = Clock::now();
    finished_.push_back(job.id);
  }
  return true;
}

void JobStore::Stop() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
    for (auto& [id, job] : jobs_) job->cancel.store(true);
    wake_.notify_all();
  }
  if (worker_.joinable()) worker_.join();
}

Json JobStore::Stats() const {
  std::lock_guard lock(mutex_);
  std::size_t running = 0;
  for (const auto& [id, job] : jobs_) if (job->state == "running") ++running;
  return {{"running", running}, {"queued", queue_.size()}, {"submitted", submitted_},
          {"refused", refused_}};
}

void JobStore::Work() {
  while (true) {
    std::shared_ptr<Job> job;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
      if (stopping_) return;
      job = queue_.front();
      queue_.pop_front();
      // Off the queue it is running (a cancel now stops it), even while it waits for a slot.
      job->state = "running";
      job->started = Clock::now();
    }
    // One slot for the whole job: the sweep runs on this thread alone.
    std::optional<CpuSlots::Lease> slot;
    while (!slot && !job->cancel.load()) {
      if (auto got = cpu_.Acquire()) slot.emplace(std::move(*got));
    }
    JobControl control{job->cancel, [this, job](std::size_t done, std::size_t total) {
                         std::lock_guard lock(mutex_);
                         job->done = done;
                         job->total = total;
                       }};
    std::string result, error;
    try {
      if (slot) {
        result = job->work(control);
      } else {
        error = "cancelled before it started";
      }
    } catch (const std::exception& e) {
      error = e.what();
    } catch (...) {
      error = "the job failed";
    }
    slot.reset();
    std::lock_guard lock(mutex_);
    job->finished = Clock::now();
    job->work = nullptr;
    if (!error.empty()) {
      job->state = "failed";
      job->error = std::move(error);
    } else {
      job->state = job->cancel.load() ? "cancelled" : "done";
      job->result = std::move(result);
    }
    finished_.push_back(job->id);
    while (finished_.size() > kept_limit_) {
      jobs_.erase(finished_.front());
      finished_.pop_front();
    }
  }
}

}  // namespace funnelras::http
