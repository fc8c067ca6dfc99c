#include "services/farm/farm_service.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <thread>

#include "common/base/parallel.h"
#include "common/base/utc.h"
#include "common/farm/job.h"
#include "common/farm/ownership.h"
#include "common/fleet/history.h"
#include "common/learn/registry.h"
#include "services/common/service.h"

namespace shoal::farm {
namespace {

using service::Log;
using service::MonotonicNs;

int64_t Ns(double s) { return static_cast<int64_t>(s * 1e9); }

// A job given up because the worker that ran it learned that another
// finished it, or because the worker stops.
struct Cancelled : std::exception {
  const char* what() const noexcept override { return "cancelled"; }
};

// A request and its spooled job carry the same fields, one way and back.
Job JobOf(const msg::LearnRequest& r) {
  Job j;
  j.request_id = r.request_id;
  j.robot_id = r.robot_id;
  j.memory_id = r.memory_id;
  j.learner = r.algorithm;
  j.parameters = r.parameters;
  j.seed = r.seed;
  j.version = r.version;
  j.base_version = r.base_version;
  j.effective_tick = r.effective_tick;
  j.restore_version = r.restore_version;
  return j;
}

msg::LearnRequest RequestOf(const Job& j) {
  msg::LearnRequest r;
  r.robot_id = j.robot_id;
  r.request_id = j.request_id;
  r.memory_id = j.memory_id;
  r.algorithm = j.learner;
  r.parameters = j.parameters;
  r.seed = j.seed;
  r.version = j.version;
  r.base_version = j.base_version;
  r.effective_tick = j.effective_tick;
  r.restore_version = j.restore_version;
  return r;
}

// The job under way, on a thread of its own so that heartbeats and acks go on.
struct Running {
  ~Running() { cancel = true; }  // an unwinding worker must not wait for a whole GA in ~jthread
  Job job;
  std::atomic<int> generation{0};
  std::atomic<double> best{0};
  std::atomic<bool> cancel{false}, finished{false};
  JobResult result;
  std::jthread thread;
};

class Worker {
 public:
  Worker(const FarmOptions& o, transport::Participant& dds, std::stop_token stop)
      : o_(o),
        stop_(std::move(stop)),
        who_("worker " + std::to_string(o.worker_id)),
        instance_(service::InstanceId()),
        history_(o.event_log, who_, instance_),
        spool_(o.spool, o.limits),
        members_(o.worker_id, Ns(o.deadline_s)),
        pool_(o.threads),
        signal_(std::make_shared<transport::Signal>()),
        status_w_(dds.CreateWriter(transport::topics::kLearnStatus)),
        controller_w_(dds.CreateWriter(transport::topics::kController)),
        beat_w_(dds.CreateWriter(transport::topics::kFarmWorker)),
        memory_w_(dds.CreateWriter(transport::topics::kMemory)),
        request_w_(dds.CreateWriter(transport::topics::kLearnRequest)),
        memory_r_(dds.CreateReader(transport::topics::kMemory, signal_)),
        request_r_(dds.CreateReader(transport::topics::kLearnRequest, signal_)),
        status_r_(dds.CreateReader(transport::topics::kLearnStatus, signal_)),
        controller_r_(dds.CreateReader(transport::topics::kController, signal_)),
        beat_r_(dds.CreateReader(transport::topics::kFarmWorker, signal_)),
        robot_r_(dds.CreateReader(transport::topics::kRobotStatus, signal_)) {}

  int Run() {
    std::vector<std::string> errors;
    std::vector<std::pair<std::string, uint64_t>> mine;  // (received, request): what this worker pushed, oldest first
    for (Job& j : spool_.LoadJobs(&errors)) {
      if (j.state == Job::State::kDone && j.worker == who_) mine.emplace_back(j.received_utc, j.request_id);
      jobs_[j.request_id] = std::move(j);
    }
    std::sort(mine.begin(), mine.end());
    for (size_t i = mine.size() > kDoneInBeat ? mine.size() - kDoneInBeat : 0; i < mine.size(); ++i)
      done_requests_.push_back(mine[i].second);
    for (const std::string& e : errors) Log(who_, "set aside a bad spool file: " + e);
    size_t open = 0;
    for (const auto& [id, j] : jobs_) open += j.state == Job::State::kQueued;
    if (!o_.quiet)
      Log(who_, "up (" + instance_ + "), spool " + spool_.dir() + ": " + std::to_string(jobs_.size()) + " jobs, " +
                    std::to_string(open) + " not done");
    start_ns_ = MonotonicNs();
    history_.Record({.event = "start"});
    int64_t last_beat = 0, last_progress = 0;
    while (!stop_.stop_requested()) {
      signal_->WaitFor(std::chrono::milliseconds(20));
      const int64_t now = MonotonicNs();
      Drain(now);
      if (now - last_beat >= Ns(o_.heartbeat_s)) {
        Beat(false);
        last_beat = now;
      }
      CheckPending(now);
      HandOn(now);
      if (running_ && running_->finished) Finish();
      if (running_ && now - last_progress >= Ns(o_.progress_period_s)) {
        PublishRunning();
        last_progress = now;
      }
      // A worker just heard may still be delivering its transient-local
      // controllers (what it finished while this one was down): wait for them.
      if (!running_ && Ready(now) && now - newcomer_ns_ >= Ns(o_.newcomer_s)) StartNext(now);
    }
    if (running_) {
      running_->cancel = true;
      running_->thread.join();
      running_.reset();  // its job stays queued in the spool: the next owner runs it
    }
    Beat(true);
    if (!o_.quiet) Log(who_, "stopped: " + std::to_string(done_) + " done, " + std::to_string(failed_) + " failed");
    return 0;
  }

 private:
  void Drain(int64_t now) {
    beat_r_.ForEach([&](const msg::FarmWorker& b) {
      if (b.worker_id == o_.worker_id && b.instance != instance_ && !b.stopping && b.instance != twin_) {
        twin_ = b.instance;
        Log(who_, "warning: another process (" + b.instance + ") also runs as worker " + std::to_string(b.worker_id) +
                      "; give each worker its own --worker id");
      }
      members_.Heard(b.worker_id, now, b.stopping);
      if (b.worker_id != o_.worker_id)
        for (uint64_t id : b.done_requests) MarkDone(id, "done by worker " + std::to_string(b.worker_id));
      // A worker new to this one (started, or restarted with another spool)
      // may lack requests made while it was down; hand them on, so that
      // whoever comes to own one has it.
      if (b.worker_id != o_.worker_id && !b.stopping) {
        std::string& known = instances_[b.worker_id];
        if (known != b.instance) {
          known = b.instance;
          newcomer_ns_ = now;
          Resync(b.worker_id);
        }
      }
    });
    controller_r_.ForEach([&](const msg::Controller& c) { OnController(c); });
    robot_r_.ForEach([&](const msg::RobotStatus& r) { OnRobotStatus(r); });
    status_r_.ForEach([&](const msg::LearnStatus& s) { OnStatus(s); });
    memory_r_.ForEach([&](const msg::RecentMemory& m) { OnMemory(m); });
    request_r_.ForEach([&](const msg::LearnRequest& r) { OnRequest(r, now); });
  }

  // Every network pushed to a robot is kept by version: what a rollback re-issues.
  void OnController(const msg::Controller& c) {
    uint64_t& newest = pushed_[c.robot_id];
    newest = std::max(newest, c.version);
    // Another worker finished a request this one also holds.
    if (c.request_id != 0) MarkDone(c.request_id, "done by another worker (controller v" + std::to_string(c.version) + " seen)");
    if (!kept_.insert({c.robot_id, c.version}).second || spool_.HasNetwork(c.robot_id, c.version)) return;
    try {
      nn::Provenance prov{c.learner, c.parameters, c.seed, c.fitness, c.fitness_kind, c.version, ""};
      spool_.SaveNetwork(c.robot_id, c.version, service::FromWire(c), prov);
    } catch (const std::exception& e) {
      Log(who_, "controller v" + std::to_string(c.version) + " of robot " + std::to_string(c.robot_id) +
                    " not kept: " + e.what());
    }
  }

  // The robot's own result for a controller it ran on probation: kept in the
  // spool beside the network (what a model's ranking is checked against).
  void OnRobotStatus(const msg::RobotStatus& r) {
    if (r.judged_version == 0 || !std::isfinite(r.judged_level) || !std::isfinite(r.judged_baseline) ||
        !judged_.insert({r.robot_id, r.judged_version}).second || spool_.HasResult(r.robot_id, r.judged_version))
      return;
    try {
      spool_.SaveResult({.robot_id = r.robot_id,
                         .version = r.judged_version,
                         .tick = r.judged_tick,
                         .kept = r.judged_kept,
                         .level = r.judged_level,
                         .baseline = r.judged_baseline});
      if (!o_.quiet)
        Log(who_, "robot " + std::to_string(r.robot_id) + " " + (r.judged_kept ? "kept" : "rolled back") + " v" +
                      std::to_string(r.judged_version) + " at tick " + std::to_string(r.judged_tick) +
                      ": probation level " + std::to_string(r.judged_level) + " against " +
                      std::to_string(r.judged_baseline) + " before");
    } catch (const std::exception& e) {
      Log(who_, "robot " + std::to_string(r.robot_id) + "'s result for v" + std::to_string(r.judged_version) +
                    " not kept: " + e.what());
    }
  }

  void OnStatus(const msg::LearnStatus& s) {
    if (s.worker == who_) return;
    if (s.state == msg::LearnState::kDone) MarkDone(s.request_id, "done by " + s.worker);
    // Only the owner's failure is the request's: another worker's may be its
    // own (a memory it missed, its queue for the flood rule).
    const std::vector<uint32_t> live = members_.Live(MonotonicNs());
    if (s.state == msg::LearnState::kFailed && s.worker == "worker " + std::to_string(OwnerOf(s.request_id, live))) {
      auto it = jobs_.find(s.request_id);
      if (running_ && running_->job.request_id == s.request_id) running_->cancel = true;
      if (it != jobs_.end() && it->second.state == Job::State::kQueued) {
        it->second.state = Job::State::kFailed;
        it->second.message = s.message;
        it->second.worker = s.worker;
        Save(it->second);
      }
    }
  }

  void MarkDone(uint64_t request_id, const std::string& why) {
    pending_.erase(request_id);
    auto it = jobs_.find(request_id);
    if (it == jobs_.end() || it->second.state != Job::State::kQueued) return;
    it->second.state = Job::State::kDone;
    it->second.message = why;
    Save(it->second);
    if (running_ && running_->job.request_id == request_id) running_->cancel = true;
  }

  void OnMemory(const msg::RecentMemory& m) {
    const auto key = std::make_pair(m.robot_id, m.memory_id);
    if (refused_.contains(key) || spool_.HasMemory(m.robot_id, m.memory_id)) return;
    memory::MemoryFile f = service::FromWire(m);
    try {
      spool_.SaveMemory(m.robot_id, m.memory_id, f);
    } catch (const std::exception& e) {
      refused_[key] = e.what();
      Log(who_, std::string("refused a memory: ") + e.what());
    }
  }

  void OnRequest(const msg::LearnRequest& r, int64_t now) {
    if (auto it = jobs_.find(r.request_id); it != jobs_.end()) {
      Acknowledge(it->second);  // the robot missed the answer: say it again
      return;
    }
    Job j = JobOf(r);
    j.received_utc = NowUtc();
    if (auto it = refused_.find({r.robot_id, r.memory_id}); it != refused_.end() && r.restore_version == 0)
      return Fail(j, it->second);
    if (r.restore_version == 0) {
      // A learner that does not exist, or settings it does not take, fail now, not after a queue.
      try {
        const learn::Learner& l = learn::FindLearner(r.algorithm);
        if (l.input == learn::LearnerInput::kTeacherSamples)
          throw std::invalid_argument("learner '" + r.algorithm + "' needs a teacher's samples: it stays onboard");
        farm::CheckBudget(learn::ParseSettings(l, r.parameters, r.seed));
      } catch (const std::exception& e) {
        return Fail(j, e.what());
      }
    }
    // A flood is judged where the robot's request arrives; one handed on was
    // admitted by a worker already, and refusing it here would fail a job
    // that worker runs.
    uint32_t queued = 0;
    for (const auto& [id, q] : jobs_) queued += q.robot_id == r.robot_id && q.state == Job::State::kQueued;
    if (!r.handed_on && queued >= o_.max_queued_per_robot)
      return Fail(j, "robot " + std::to_string(r.robot_id) + " has " + std::to_string(queued) +
                         " requests queued already (at most " + std::to_string(o_.max_queued_per_robot) + ")");
    if (r.restore_version == 0 && !spool_.HasMemory(r.robot_id, r.memory_id)) {
      pending_.try_emplace(r.request_id, Pending{j, now});  // its memory may still be on the way
      return;
    }
    Queue(j);
  }

  void Queue(Job j) {
    pending_.erase(j.request_id);
    // On disk before the robot hears it was taken; unsaved, it is not taken
    // (the robot sends it again).
    if (!Save(j)) return;
    history_.Record({.event = "spooled", .worker = who_, .robot = j.robot_id, .request = j.request_id});
    Acknowledge(jobs_[j.request_id] = j);
    // The robot stops sending once one worker acknowledged: a worker that
    // matched it late would lack the request. Hand it on once, a moment
    // later, so that every live worker spools it and any can finish it.
    hand_on_.emplace_back(MonotonicNs() + Ns(o_.hand_on_s), j.request_id);
  }

  void HandOn(int64_t now) {
    while (!hand_on_.empty() && hand_on_.front().first <= now) {
      auto it = jobs_.find(hand_on_.front().second);
      hand_on_.pop_front();
      if (it != jobs_.end() && it->second.state == Job::State::kQueued) SendRequest(it->second);
    }
  }

  void CheckPending(int64_t now) {
    for (auto it = pending_.begin(); it != pending_.end();) {
      Pending& p = it->second;
      ++it;  // Queue and Fail erase from pending_
      if (auto r = refused_.find({p.job.robot_id, p.job.memory_id}); r != refused_.end()) {
        Fail(p.job, r->second);
      } else if (spool_.HasMemory(p.job.robot_id, p.job.memory_id)) {
        Queue(p.job);
      } else if (now - p.since >= Ns(o_.memory_wait_s)) {
        Fail(p.job, "robot " + std::to_string(p.job.robot_id) + " has no memory " + std::to_string(p.job.memory_id) +
                        " in " + who_ + "'s spool (waited " + std::to_string(o_.memory_wait_s) + " s for it)");
      }
    }
  }

  void Fail(Job j, const std::string& why) {
    pending_.erase(j.request_id);
    j.state = Job::State::kFailed;
    j.message = why;
    j.worker = who_;
    Save(j);
    jobs_[j.request_id] = j;
    ++failed_;
    Publish(j, msg::LearnState::kFailed, 0, 0, why);
    Log(who_, "request " + std::to_string(j.request_id) + " of robot " + std::to_string(j.robot_id) + " failed: " + why);
  }

  void Acknowledge(const Job& j) {
    switch (j.state) {
      case Job::State::kQueued:
        if (running_ && running_->job.request_id == j.request_id) return PublishRunning();
        return Publish(j, msg::LearnState::kQueued, 0, 0, "spooled by " + who_);
      case Job::State::kDone: return Publish(j, msg::LearnState::kDone, 0, 0, j.message);
      case Job::State::kFailed: return Publish(j, msg::LearnState::kFailed, 0, 0, j.message);
    }
  }

  void Publish(const Job& j, msg::LearnState state, uint32_t generation, double best, const std::string& message) {
    msg::LearnStatus s;
    s.robot_id = j.robot_id;
    s.request_id = j.request_id;
    s.state = state;
    s.generation = generation;
    s.best_fitness = best;
    s.controller_version = state == msg::LearnState::kDone ? j.version : 0;
    s.worker = who_;
    s.message = message;
    status_w_.Write(s);
  }

  void PublishRunning() {
    Publish(running_->job, msg::LearnState::kRunning, static_cast<uint32_t>(running_->generation.load()),
            running_->best.load(), running_->job.learner + " on " + who_);
  }

  bool Save(const Job& j) {
    try {
      spool_.SaveJob(j);
      return true;
    } catch (const std::exception& e) {
      Log(who_, std::string("error: cannot spool a job: ") + e.what());
      return false;
    }
  }

  void StartNext(int64_t now) {
    for (auto& [id, j] : jobs_) {
      if (j.state != Job::State::kQueued || !members_.Owns(id, now)) continue;
      // A version the robot already runs (pushed while this worker was down) needs no work.
      if (auto it = pushed_.find(j.robot_id); it != pushed_.end() && it->second >= j.version) {
        Fail(j, "robot " + std::to_string(j.robot_id) + " was pushed v" + std::to_string(it->second) +
                    " already, not older than this request's v" + std::to_string(j.version));
        return;  // Fail changed jobs_: look again on the next pass
      }
      running_ = std::make_unique<Running>();
      running_->job = j;
      Running* r = running_.get();
      if (!o_.quiet)
        Log(who_, "request " + std::to_string(id) + ": " + (j.restore_version ? "rollback" : j.learner) + " for robot " +
                      std::to_string(j.robot_id) + " -> v" + std::to_string(j.version));
      r->thread = std::jthread([this, r] {
        try {
          r->result = RunJob(
              r->job, spool_, pool_,
              [r](const ga::GenerationStats& st) {
                r->generation = st.generation + 1;
                r->best = st.best;
                if (r->cancel) throw Cancelled();
              },
              o_.sim_base);
        } catch (...) {
          r->result = {};
          r->result.message = "the job ended in an unexpected error";  // RunJob reports its own; this keeps the worker up
        }
        r->finished = true;
        signal_->Notify();
      });
      PublishRunning();
      return;
    }
  }

  void Finish() {
    running_->thread.join();
    std::unique_ptr<Running> r = std::move(running_);
    auto it = jobs_.find(r->job.request_id);
    if (r->cancel || it == jobs_.end() || it->second.state != Job::State::kQueued) return;  // finished elsewhere
    Job& j = it->second;
    if (!r->result.ok()) return Fail(j, r->result.message);
    nn::Provenance prov = r->result.provenance;
    prov.version = j.version;
    msg::Controller c = service::ToWire(*r->result.network, prov, j.robot_id, j.version);
    c.request_id = j.request_id;
    c.effective_tick = j.effective_tick;
    try {
      spool_.SaveNetwork(j.robot_id, j.version, *r->result.network, prov);
    } catch (const std::exception& e) {
      Log(who_, std::string("warning: network not kept in the spool: ") + e.what());
    }
    controller_w_.Write(c);
    history_.Record({.event = "sent", .worker = who_, .robot = j.robot_id, .version = j.version, .request = j.request_id});
    pushed_[j.robot_id] = std::max(pushed_[j.robot_id], j.version);
    j.state = Job::State::kDone;
    j.worker = who_;
    j.message = r->result.message;
    Save(j);
    ++done_;
    done_requests_.push_back(j.request_id);
    if (done_requests_.size() > kDoneInBeat) done_requests_.pop_front();
    Publish(j, msg::LearnState::kDone, static_cast<uint32_t>(r->result.generations), r->result.score, j.message);
    if (!o_.quiet) Log(who_, "request " + std::to_string(j.request_id) + " done: v" + std::to_string(j.version) + " pushed to robot " +
                                 std::to_string(j.robot_id) + " (" + j.message + ")");
  }

  // The request (and its memory) on the farm's topics again, for peers.
  bool SendRequest(const Job& j) {
    if (j.restore_version == 0) {
      try {
        memory_w_.Write(service::ToWire(spool_.LoadMemory(j.robot_id, j.memory_id), j.memory_id, j.base_version));
      } catch (const std::exception& e) {
        Log(who_, std::string("cannot hand on a memory: ") + e.what());
        return false;
      }
    }
    msg::LearnRequest r = RequestOf(j);
    r.handed_on = true;
    request_w_.Write(r);
    return true;
  }

  void Resync(uint32_t newcomer) {
    size_t sent = 0;
    for (const auto& [id, j] : jobs_)
      if (j.state == Job::State::kQueued) sent += SendRequest(j);
    if (sent && !o_.quiet)
      Log(who_, "handed " + std::to_string(sent) + " queued request(s) on to worker " + std::to_string(newcomer));
  }

  void Beat(bool stopping) {
    msg::FarmWorker b;
    b.worker_id = o_.worker_id;
    b.instance = instance_;
    b.beat = ++beats_;
    const int64_t now = MonotonicNs();
    for (const auto& [id, j] : jobs_) {
      if (j.state != Job::State::kQueued) continue;
      ++b.spooled;
      b.owned += members_.Owns(id, now);
    }
    b.running_request = running_ ? running_->job.request_id : 0;
    b.generation = running_ ? static_cast<uint32_t>(running_->generation.load()) : 0;
    b.done = done_;
    b.failed = failed_;
    b.stopping = stopping;
    b.ready = Ready(now);
    b.done_requests.assign(done_requests_.begin(), done_requests_.end());
    beat_w_.Write(b);
  }

  bool Ready(int64_t now) const { return now - start_ns_ >= Ns(o_.startup_s); }

  struct Pending {
    Job job;
    int64_t since;
  };

  const FarmOptions& o_;
  std::stop_token stop_;
  std::string who_, instance_, twin_;
  fleet::HistoryLog history_;
  Spool spool_;
  Membership members_;
  ThreadPool pool_;
  std::shared_ptr<transport::Signal> signal_;
  transport::Writer<msg::LearnStatus> status_w_;
  transport::Writer<msg::Controller> controller_w_;
  transport::Writer<msg::FarmWorker> beat_w_;
  transport::Writer<msg::RecentMemory> memory_w_;
  transport::Writer<msg::LearnRequest> request_w_;
  transport::Reader<msg::RecentMemory> memory_r_;
  transport::Reader<msg::LearnRequest> request_r_;
  transport::Reader<msg::LearnStatus> status_r_;
  transport::Reader<msg::Controller> controller_r_;
  transport::Reader<msg::FarmWorker> beat_r_;
  transport::Reader<msg::RobotStatus> robot_r_;
  std::map<uint64_t, Job> jobs_;
  std::map<uint64_t, Pending> pending_;
  std::map<std::pair<uint32_t, uint64_t>, std::string> refused_;
  std::map<uint32_t, uint64_t> pushed_;  // newest version seen per robot
  std::map<uint32_t, std::string> instances_;  // the other workers' processes, as last heard
  std::set<std::pair<uint32_t, uint64_t>> kept_;  // (robot, version) in the spool's networks/
  std::set<std::pair<uint32_t, uint64_t>> judged_;  // (robot, version) in the spool's results/
  std::deque<std::pair<int64_t, uint64_t>> hand_on_;  // (when, request)
  static constexpr size_t kDoneInBeat = 128;
  std::deque<uint64_t> done_requests_;  // what this process pushed, for its beat
  std::unique_ptr<Running> running_;
  uint64_t beats_ = 0, done_ = 0, failed_ = 0;
  int64_t start_ns_ = 0, newcomer_ns_ = 0;
};

}  // namespace
}  // namespace shoal::farm

namespace shoal::service {

template <>
int Service<farm::FarmOptions>::Run(std::stop_token stop) {
  farm::Worker w(options_, dds_, std::move(stop));
  return w.Run();
}

}  // namespace shoal::service
