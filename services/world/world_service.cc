#include "services/world/world_service.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <iterator>
#include <array>
#include <map>
#include <unordered_map>
#include <cmath>
#include <thread>

#include "common/base/atomic_file.h"
#include "common/fleet/history.h"
#include "common/sim/world.h"
#include "services/common/service.h"

namespace shoal::world {
namespace {

using service::Log;
using service::MonotonicNs;

struct Follower {
  bool assigned = false;
  int leader = -1;
  std::vector<int> repel;
  bool ready = false;          // status says it has an assignment and a controller
  int64_t last_seen = 0;       // monotonic ns of its last status or action
  std::string instance;
  sim::Action action;          // what it does until it says otherwise
  uint64_t answered_tick = UINT64_MAX;
  uint64_t action_tick = UINT64_MAX;  // tick of the action in `action`
  bool gone_logged = false;
  uint32_t batch_host = 0;  // > 0: its readings go out in that host's SensorBatch
  int64_t written_ns = 0;   // when the write of its reading (or its host's batch) of written_tick began
  uint64_t written_tick = UINT64_MAX;
};

// The world's report has no use for the formation's loss trace, and at
// 10 000 robots its cost per tick is not nothing.
formation::FormationParams Untraced(formation::FormationParams p) {
  p.trace_losses = false;
  return p;
}

double Percentile(std::vector<float> v, double q) {
  if (v.empty()) return 0;
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(i), v.end());
  return v[i];
}

class WorldRunner {
  std::stop_token stop_;  // first: set before the readers whose handlers may check it
 public:
  WorldRunner(const WorldOptions& o, transport::Participant& dds, std::stop_token stop)
      : stop_(std::move(stop)),
        o_(o),
        n_(o.params.robots),
        world_(o.params.sim, formation::StartPoses(o.params, o.leader.start_heading, o.leader.start)),
        ear_rng_(formation::EarRng(o.params.seed)),
        signal_(std::make_shared<transport::Signal>()),
        sensor_w_(dds.CreateWriter(transport::topics::kSensor)),
        pose_w_(dds.CreateWriter(transport::topics::kPose)),
        clock_w_(dds.CreateWriter(transport::topics::kWorldClock)),
        batch_w_(dds.CreateWriter(transport::topics::kSensorBatch)),
        action_r_(dds.CreateReader(transport::topics::kAction, signal_)),
        action_batch_r_(dds.CreateReader(transport::topics::kActionBatch, signal_)),
        leader_r_(dds.CreateReader(transport::topics::kLeaderCommand, signal_)),
        status_r_(dds.CreateReader(transport::topics::kRobotStatus, signal_)),
        formation_r_(dds.CreateReader(transport::topics::kFormation, signal_)),
        followers_(static_cast<size_t>(n_)),
        readings_(static_cast<size_t>(n_)),
        actions_(static_cast<size_t>(n_)),
        observer_(Untraced(o.params), formation::Assignment::For(o.params.kind, n_)),
        history_(o.event_log, "world", service::InstanceId()) {
    hop_stride_ = std::max<uint64_t>(1, static_cast<uint64_t>(n_) / 64);
    steps_ = static_cast<uint64_t>(std::llround(o.params.duration / o.params.sim.dt));
    history_.Record({.event = "start"});
    // The acoustic rendering mode listens to every band, so the console may reassign leaders.
    if (o.params.ears) ears_ = o.params.ears(formation::Assignment::For(o.params.kind, n_).leader_of);
  }

  int Run() {
    if (!WaitForRobots()) return rejoin_ ? service::kExitRejoin : stop_.stop_requested() ? 3 : 2;
    start_ns_ = MonotonicNs();
    bool finished = false;
    uint64_t k = 0;
    for (; k < steps_ && !finished; ++k) {
      if (stop_.stop_requested()) break;
      PrepareTick(k);
      if (o_.lockstep) {
        if (!LockstepWait(k)) break;
      } else {
        RealTimeWait(k);
      }
      Step(k);
      finished = leader_finished_;
      if (k % 10 == 0) PublishClock(msg::WorldState::kRunning);
    }
    const bool complete = finished || k == steps_;
    Finish(complete, finished);
    return complete ? 0 : 3;
  }

 private:
  // ---- intake ---------------------------------------------------------------
  void Drain(uint64_t tick) {
    const int64_t now = MonotonicNs();
    status_r_.ForEach([&](const msg::RobotStatus& s) {
      if (s.robot_id == 0 || s.robot_id >= static_cast<uint32_t>(n_)) return;
      Follower& f = followers_[s.robot_id];
      const bool ready = s.has_assignment && s.controller != "none";
      if (ready && f.gone_logged && started_) {
        Log("world", "robot " + std::to_string(s.robot_id) + " (re)joined at tick " + std::to_string(tick));
        history_.Record({.event = "rejoined", .detail = "tick " + std::to_string(tick), .robot = s.robot_id});
      }
      if (ready) f.gone_logged = false;
      f.ready = ready;
      // A host names itself by its lowest robot id: anything else is not a host of this robot.
      f.batch_host = s.batch_host > 0 && s.batch_host <= s.robot_id ? s.batch_host : 0;
      if (f.batch_host > 0) host_seen_[s.instance] = now;
      f.last_seen = now;
      f.instance = s.instance;
    });
    formation_r_.ForEach([&](const msg::FormationAssignment& a) {
      if (a.robot_id == 0 || a.robot_id >= static_cast<uint32_t>(n_)) return;
      if (a.leader_id < 0 || a.leader_id >= n_ || a.leader_id == static_cast<int>(a.robot_id)) return;
      Follower& f = followers_[a.robot_id];
      f.assigned = true;
      f.leader = a.leader_id;
      f.repel.clear();
      for (uint32_t j : a.repel_ids)
        if (j < static_cast<uint32_t>(n_) && j != a.robot_id) f.repel.push_back(static_cast<int>(j));
    });
    action_r_.ForEach([&](const msg::ActionCommand& a) { OnAction(a, tick, now); });
    action_batch_r_.ForEach([&](const msg::ActionBatch& b) {
      for (const msg::ActionCommand& a : b.actions) OnAction(a, tick, now);
    });
    leader_r_.ForEach([&](const msg::LeaderCommand& c) {
      if (c.robot_id != 0 || !std::isfinite(c.turn) || !std::isfinite(c.speed)) {
        ++refused_;
        return;
      }
      console_seen_ = now;
      console_gone_ = false;
      if (!started_ || c.tick > tick) return;
      if (c.tick == tick) {
        leader_tick_ = tick;
      } else if (o_.lockstep || (leader_cmd_tick_ != UINT64_MAX && c.tick <= leader_cmd_tick_)) {
        return;
      }
      leader_cmd_tick_ = c.tick;
      leader_action_ = {c.turn, c.speed};
      leader_finished_cmd_ = c.finished;
    });
  }

  // One robot's answer, alone or from its host's batch.
  void OnAction(const msg::ActionCommand& a, uint64_t tick, int64_t now) {
    if (a.robot_id == 0 || a.robot_id >= static_cast<uint32_t>(n_) || !std::isfinite(a.turn) ||
        !std::isfinite(a.speed)) {
      ++refused_;
      return;
    }
    Follower& f = followers_[a.robot_id];
    f.last_seen = now;
    if (!started_ || a.tick > tick) return;
    const sim::Action act = a.kind == msg::ActionKind::kStop ? sim::Action{0, 0} : sim::Action{a.turn, a.speed};
    const bool fresh = f.action_tick == UINT64_MAX || a.tick > f.action_tick;
    if (!fresh) return;  // a re-sent answer
    if (tick - a.tick < kPublishRing) {
      const int64_t published = published_ns_[a.tick % kPublishRing];
      latency_us_.push_back(static_cast<float>(static_cast<double>(now - published) / 1e3));
      if (f.written_tick == a.tick && (a.robot_id + a.tick) % hop_stride_ == 0) RecordHops(f.written_ns, published, a);
    }
    if (a.tick == tick) {
      f.answered_tick = tick;
    } else if (o_.lockstep) {
      return;  // lockstep applies an action only to its own tick
    } else {
      ++late_arrivals_;  // real time: too late for its tick, still the robot's latest wish
    }
    f.action = act;
    f.action_tick = a.tick;
  }

  // The round trip in four hops, from one clock when the robot runs on this
  // machine (CLOCK_MONOTONIC); from another host's clock the hops make no
  // sense and are only counted.
  void RecordHops(int64_t written, int64_t published, const msg::ActionCommand& a) {
    const int64_t now = MonotonicNs();  // not the drain's start: this answer may have come during the drain
    // In order first: the robot's stamps come off the wire, and subtracting
    // a hostile one from ours could overflow. Once ordered between two of
    // our own clock readings, every difference is bounded by theirs.
    const int64_t stamp[5] = {published, written, a.received_ns, a.answered_ns, now};
    if (!std::is_sorted(std::begin(stamp), std::end(stamp)) || now - published > 60'000'000'000) {
      ++hops_unknown_;
      return;
    }
    for (int i = 0; i < 4; ++i)
      hops_us_[i].push_back(static_cast<float>(static_cast<double>(stamp[i + 1] - stamp[i]) / 1e3));
  }

  void LogGone(int i) {
    Follower& f = followers_[i];
    if (f.gone_logged) return;
    const std::string why = f.ready ? "no status for " + Fixed(o_.robot_timeout_s) + " s"
                                    : "it reports no controller or no assignment";
    Log("world", "robot " + std::to_string(i) + " is gone (" + why + "); it stands still until it rejoins");
    history_.Record({.event = "gone", .detail = why, .robot = static_cast<uint32_t>(i)});
    f.gone_logged = true;
  }

  // A batched host's robots share its heartbeat: it reports each of them
  // less often than the timeout (RobotOptions::status_rate_cap). By process
  // (its instance), not by host id: a host restarted with fewer robots is
  // not the heartbeat of those it dropped.
  bool Live(const Follower& f, int64_t now) const {
    int64_t seen = f.last_seen;
    if (f.batch_host > 0)
      if (auto it = host_seen_.find(f.instance); it != host_seen_.end()) seen = std::max(seen, it->second);
    return f.ready && now - seen < static_cast<int64_t>(o_.robot_timeout_s * 1e9);
  }

  bool WaitForRobots() {
    const int64_t t0 = MonotonicNs();
    int64_t last_clock = 0, ready_at = 0, last_progress = t0;
    if (!o_.quiet)
      Log("world", std::string(o_.lockstep ? "lockstep" : "real-time") + ", " + std::to_string(n_) +
                       " robots, waiting for followers 1-" + std::to_string(n_ - 1));
    while (!stop_.stop_requested()) {
      Drain(0);
      const int64_t now = MonotonicNs();
      // As ranges: at ten thousand robots a list of each id is a 50 kB line.
      std::vector<uint32_t> not_ready;
      for (int i = 1; i < n_; ++i)
        if (!followers_[i].assigned || !Live(followers_[i], now)) not_ready.push_back(static_cast<uint32_t>(i));
      const bool console_missing = now - console_seen_ > static_cast<int64_t>(o_.robot_timeout_s * 1e9);
      const bool all_ready = not_ready.empty() && !console_missing;
      if (!all_ready) ready_at = 0;
      else if (ready_at == 0) ready_at = now;
      // Ready: once the start delay has passed (time for a recorder to match).
      if (all_ready && now - ready_at >= static_cast<int64_t>(o_.start_delay_s * 1e9)) {
        started_ = true;
        start_wait_s_ = static_cast<double>(now - t0) / 1e9;
        if (!o_.quiet) Log("world", "all robots ready after " + Fixed(static_cast<double>(now - t0) / 1e9) + " s; running");
        return true;
      }
      // The console is heard by its leader commands or its assignments; a
      // robot by its status or actions. A world that matched the console but
      // no robot (or the reverse) is as stuck as one that matched no one:
      // Fast DDS 2.9.1 now and then never matches one direction of a secure pair.
      // The console's leader commands heard but never one of its assignments
      // is one pair of the two unmatched (seen in a compose secure fleet:
      // every robot heard, none assigned, until the start timeout).
      const bool heard_assignment =
          std::any_of(followers_.begin(), followers_.end(), [](const auto& f) { return f.assigned; });
      const bool heard_console = console_seen_ != 0 || heard_assignment;
      const bool heard_robot =
          std::any_of(followers_.begin(), followers_.end(), [](const auto& f) { return f.last_seen != 0; });
      if (o_.rejoin_s > 0 && !(heard_console && heard_robot && heard_assignment) &&
          now - t0 > static_cast<int64_t>(o_.rejoin_s * 1e9)) {
        const std::string who = !heard_console && !heard_robot ? "no console and no robot"
                                : !heard_console               ? "no console"
                                : !heard_robot                 ? "no robot"
                                                               : "no formation assignment";
        Log("world", who + " heard for " + Fixed(o_.rejoin_s, 1) +
                         " s: starting again on a new participant (a secure pair Fast DDS never matched is shaken "
                         "hands anew)");
        rejoin_ = true;
        return false;
      }
      // Every robot ready, the world waiting out its start delay: not late.
      if (!all_ready && now - t0 > static_cast<int64_t>(o_.start_timeout_s * 1e9)) {
        const std::string robots = not_ready.empty() ? std::string()
                                   : "robots " + transport::RobotFilter::Of(not_ready).Text() + " (" +
                                         std::to_string(not_ready.size()) + " of " + std::to_string(n_ - 1) + ")";
        Log("world", "error: " + robots + (!robots.empty() && console_missing ? " and " : "") +
                         (console_missing ? "the console" : "") + " not ready after " + Fixed(o_.start_timeout_s) +
                         " s (a robot needs a formation assignment and a controller and must publish its status; the "
                         "console must pilot the leader)");
        return false;
      }
      // A large fleet takes a while to gather: say how far it is.
      if (!o_.quiet && now - last_progress > 10'000'000'000) {
        const std::string ids = transport::RobotFilter::Of(not_ready).Text();
        Log("world", "waiting: " + std::to_string(n_ - 1 - static_cast<int>(not_ready.size())) + " of " +
                         std::to_string(n_ - 1) + " followers ready" +
                         (not_ready.empty() ? std::string() : ids.size() <= 120 ? ", not yet " + ids : std::string()) +
                         (console_missing ? ", no console" : ""));
        last_progress = now;
      }
      if (now - last_clock > 250'000'000) {
        PublishClock(msg::WorldState::kWaiting);
        PublishPose(0, 0);  // lets the console answer, and so show it is there
        last_clock = now;
      }
      signal_->WaitFor(std::chrono::milliseconds(20));
    }
    return false;
  }

  // ---- one tick ---------------------------------------------------------------
  void PrepareTick(uint64_t k) {
    if (!o_.params.events.empty())
      for (const std::string& e : formation::ApplyEvents(o_.params.events, k, world_)) Log("world", "event: " + e);
    const bool noisy = world_.params().sensor_noise > 0;  // after the events: one may change it
    if (ears_) ears_->Listen(world_);
    auto hear = [&](int i, int j, Rng* rng) { return ears_ ? ears_->Hear(world_, i, j, rng) : world_.Hear(i, j, rng); };
    for (int i = 1; i < n_; ++i) {
      Follower& f = followers_[i];
      msg::SensorReading& r = readings_[i];
      const sim::SensorReading s = hear(i, f.leader, noisy ? &ear_rng_ : nullptr);
      r.robot_id = static_cast<uint32_t>(i);
      r.tick = k;
      r.left = s.left;
      r.right = s.right;
      r.intensity = 0.5 * (s.left + s.right);
      r.source = msg::SensorSource::kSim;
      r.neighbours.clear();
      for (int j : f.repel) {
        const sim::SensorReading n = hear(i, j, noisy ? &ear_rng_ : nullptr);
        r.neighbours.push_back({static_cast<uint32_t>(j), n.left, n.right});
      }
    }
    PublishAll(k);
  }

  void PublishAll(uint64_t k) {
    published_ns_[k % kPublishRing] = MonotonicNs();
    const int64_t stamp = service::NowNs();
    // Readings first: they start the robots' work; poses are for watchers.
    for (auto& [host, b] : batches_) b.readings.clear();
    for (int i = 1; i < n_; ++i) {
      readings_[i].stamp_ns = stamp;
      if (const uint32_t host = followers_[i].batch_host; host > 0) {
        msg::SensorBatch& b = batches_[host];
        b.host_id = host;
        b.tick = k;
        b.readings.push_back(readings_[i]);
      } else {
        Written(i, k, MonotonicNs());  // before the write: a robot may take the sample before Write returns
        sensor_w_.Write(readings_[i]);
      }
    }
    std::erase_if(batches_, [](const auto& e) { return e.second.readings.empty(); });
    for (const auto& [host, b] : batches_) {
      const int64_t at = MonotonicNs();  // one clock read per batch, not per robot
      for (const msg::SensorReading& r : b.readings) Written(static_cast<int>(r.robot_id), k, at);
      batch_w_.Write(b);
    }
    PublishPose(0, k);
    if (k % o_.pose_every_ticks == 0)
      for (int i = 1; i < n_; ++i) PublishPose(i, k);
  }

  void Written(int i, uint64_t k, int64_t at) {
    followers_[i].written_ns = at;
    followers_[i].written_tick = k;
  }

  void PublishPose(int i, uint64_t k) {
    const sim::RobotState& s = world_.robot(i);
    pose_w_.Write({static_cast<uint32_t>(i), k, s.pos.x, s.pos.y, s.heading, s.speed});
  }

  bool LockstepWait(uint64_t k) {
    int64_t last_send = MonotonicNs();
    // The console says nothing between ticks: it is gone when it has not
    // answered within the timeout of being asked, not of its last answer.
    // (Measured from its last answer, a tick held longer than the timeout
    // for a robot's learning made the next tick step without the leader's
    // command whenever the followers answered first: another run.)
    const int64_t asked = last_send;
    const auto resend = static_cast<int64_t>(o_.resend_s * 1e9);
    const auto timeout = static_cast<int64_t>(o_.robot_timeout_s * 1e9);
    while (!stop_.stop_requested()) {
      Drain(k);
      const int64_t now = MonotonicNs();
      bool all = true;
      for (int i = 1; i < n_; ++i) {
        Follower& f = followers_[i];
        if (f.answered_tick == k) continue;
        if (!Live(f, now)) {
          LogGone(i);
          continue;
        }
        all = false;
      }
      // Once gone, it is not waited for again until it answers.
      if (!console_gone_ && leader_tick_ != k && now - std::max(console_seen_, asked) >= timeout) console_gone_ = true;
      if (leader_tick_ != k && !console_gone_) all = false;
      if (all) return true;
      if (now - last_send > resend) {
        const auto waited_for = [&](int i) { return followers_[i].answered_tick != k && Live(followers_[i], now); };
        for (int i = 1; i < n_; ++i)
          if (followers_[i].batch_host == 0 && waited_for(i)) {
            sensor_w_.Write(readings_[i]);
            ++resends_;
          }
        // By each robot's route now, which may have changed since the tick
        // went out (a host that just started), and only what is waited for.
        std::map<uint32_t, msg::SensorBatch> again;
        for (int i = 1; i < n_; ++i)
          if (const uint32_t host = followers_[i].batch_host; host > 0 && waited_for(i)) {
            msg::SensorBatch& b = again[host];
            b.host_id = host;
            b.tick = k;
            b.readings.push_back(readings_[i]);
          }
        for (const auto& [host, b] : again) {
          batch_w_.Write(b);
          ++resends_;
        }
        if (leader_tick_ != k) {
          PublishPose(0, k);
          ++resends_;
        }
        last_send = now;
      }
      signal_->WaitFor(std::chrono::milliseconds(5));
    }
    return false;
  }

  void RealTimeWait(uint64_t k) {
    const int64_t dt = static_cast<int64_t>(o_.params.sim.dt * 1e9);
    const int64_t deadline = start_ns_ + static_cast<int64_t>(k + 1) * dt;
    while (!stop_.stop_requested()) {
      Drain(k);
      const int64_t now = MonotonicNs();
      if (now >= deadline) break;
      signal_->WaitFor(std::chrono::nanoseconds(std::min<int64_t>(deadline - now, 2'000'000)));
    }
    if (MonotonicNs() - deadline > dt) ++overruns_;  // the world itself fell behind
  }

  void Step(uint64_t k) {
    const int64_t now = MonotonicNs();
    const bool console_live = now - console_seen_ < static_cast<int64_t>(o_.robot_timeout_s * 1e9);
    if (leader_tick_ != k) ++leader_missing_;
    // Real time: the console's latest wish, even if late; a silent console (or
    // lockstep without its answer) stops the leader.
    const bool use = leader_tick_ == k || (!o_.lockstep && console_live && leader_cmd_tick_ != UINT64_MAX);
    actions_[0] = use ? leader_action_ : sim::Action{0, 0};
    for (int i = 1; i < n_; ++i) {
      Follower& f = followers_[i];
      if (f.answered_tick == k) {
        actions_[i] = f.action;
      } else if (Live(f, now)) {
        ++late_;  // real time only: lockstep waited for every live robot
        actions_[i] = f.action;
      } else {
        ++missing_;
        f.action = {0, 0};
        actions_[i] = f.action;
        LogGone(i);
      }
    }
    world_.Step(actions_);
    observer_.Observe(world_, k);
    if (!o_.trace_path.empty()) formation::AppendTrace(world_, &trace_);
    if (leader_tick_ == k && leader_finished_cmd_) leader_finished_ = true;
    ticks_ = k + 1;
  }

  // ---- output ---------------------------------------------------------------
  void PublishClock(msg::WorldState state) {
    msg::WorldClock c;
    c.world_id = o_.world_id;
    c.tick = ticks_;
    c.sim_time = world_.time();
    c.mode = o_.lockstep ? msg::ClockMode::kLockstep : msg::ClockMode::kRealTime;
    c.state = state;
    c.robots = static_cast<uint32_t>(n_);
    c.late_actions = late_;
    c.missing_actions = missing_;
    c.refused_actions = refused_;
    clock_w_.Write(c);
  }

  static std::string Fixed(double v, int digits = 1) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", digits, v);
    return buf;
  }

  void Finish(bool complete, bool leader_finished) {
    const double wall = static_cast<double>(MonotonicNs() - start_ns_) / 1e9;
    for (int rep = 0; rep < 5; ++rep) {
      PublishClock(msg::WorldState::kFinished);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    const formation::FormationResult r = observer_.Finish(world_, leader_finished);
    nlohmann::json j = {
        {"kind", "world"},
        {"clock", o_.lockstep ? "lockstep" : "real_time"},
        {"complete", complete},
        {"robots", n_},
        {"ticks", ticks_},
        {"simulated_seconds", world_.time()},
        {"wall_seconds", wall},
        {"ticks_per_second", wall > 0 ? static_cast<double>(ticks_) / wall : 0.0},
        {"start_wait_seconds", start_wait_s_},
        {"leader_finished", leader_finished},
        {"mean_distance_m", r.mean_distance},
        {"max_distance_m", r.max_distance},
        {"lost_leader_events", r.lost_leader_events},
        {"collisions", r.collisions},
        {"collisions_after_settle", r.collisions_settled},
        {"late_actions", late_},
        {"late_arrivals", late_arrivals_},
        {"missing_actions", missing_},
        {"refused_actions", refused_},
        {"leader_missing", leader_missing_},
        {"resends", resends_},
        {"batched_robots", std::count_if(followers_.begin(), followers_.end(), [](const Follower& f) { return f.batch_host > 0; })},
        {"world_overruns", overruns_},
        {"latency_us", {{"samples", latency_us_.size()},
                        {"p50", Percentile(latency_us_, 0.5)},
                        {"p99", Percentile(latency_us_, 0.99)},
                        {"max", latency_us_.empty() ? 0.0 : *std::max_element(latency_us_.begin(), latency_us_.end())}}},
    };
    static constexpr const char* kHops[4] = {"world_write", "to_robot", "in_robot", "to_world"};
    nlohmann::json hops = {{"samples", hops_us_[0].size()}, {"unknown", hops_unknown_}};
    for (int i = 0; i < 4; ++i)
      hops[kHops[i]] = {{"p50", Percentile(hops_us_[i], 0.5)}, {"p99", Percentile(hops_us_[i], 0.99)}};
    j["hops_us"] = hops;
    nlohmann::json pairs = nlohmann::json::array();
    for (const auto& p : r.pairs)
      pairs.push_back({{"follower", p.follower}, {"leader", p.leader}, {"mean", p.mean}, {"max", p.max}, {"final", p.final},
                       {"lost_events", p.lost_events}});
    j["pairs"] = pairs;
    if (!o_.trace_path.empty()) WriteFileAtomic(o_.trace_path, trace_);
    if (!o_.report_path.empty()) WriteFileAtomic(o_.report_path, j.dump(1) + "\n");
    history_.Record({.event = complete ? "finished" : "stopped",
                     .detail = std::to_string(ticks_) + " ticks, missing " + std::to_string(missing_) + ", late " +
                               std::to_string(late_) + ", refused " + std::to_string(refused_) + ", resends " +
                               std::to_string(resends_)});
    if (!o_.quiet)
      Log("world", std::string(complete ? "finished" : "stopped") + " after " + std::to_string(ticks_) + " ticks (" +
                       Fixed(world_.time()) + " s simulated, " + Fixed(wall, 2) + " s wall): mean distance " +
                       Fixed(r.mean_distance, 2) + " m, max " + Fixed(r.max_distance, 2) + " m, lost-leader " +
                       std::to_string(r.lost_leader_events) + ", late " + std::to_string(late_) + ", missing " +
                       std::to_string(missing_) + ", refused " + std::to_string(refused_) + ", resends " +
                       std::to_string(resends_));
  }

  const WorldOptions& o_;
  const int n_;
  sim::World world_;
  std::unique_ptr<sim::SensorModel> ears_;  // null: the analytic ears
  Rng ear_rng_;
  std::shared_ptr<transport::Signal> signal_;
  transport::Writer<msg::SensorReading> sensor_w_;
  transport::Writer<msg::Pose> pose_w_;
  transport::Writer<msg::WorldClock> clock_w_;
  transport::Writer<msg::SensorBatch> batch_w_;
  transport::Reader<msg::ActionCommand> action_r_;
  transport::Reader<msg::ActionBatch> action_batch_r_;
  transport::Reader<msg::LeaderCommand> leader_r_;
  transport::Reader<msg::RobotStatus> status_r_;
  transport::Reader<msg::FormationAssignment> formation_r_;
  std::vector<Follower> followers_;
  std::vector<msg::SensorReading> readings_;
  std::map<uint32_t, msg::SensorBatch> batches_;  // this tick's, by host
  std::unordered_map<std::string, int64_t> host_seen_;  // a batched host's last status by instance, monotonic ns
  std::vector<sim::Action> actions_;
  formation::FormationObserver observer_;
  uint64_t steps_ = 0, ticks_ = 0;
  bool started_ = false;
  static constexpr uint64_t kPublishRing = 256;
  int64_t start_ns_ = 0, console_seen_ = 0;
  bool console_gone_ = false;  // lockstep: timed out once, not waited for until it answers again
  std::vector<int64_t> published_ns_ = std::vector<int64_t>(kPublishRing, 0);
  uint64_t leader_tick_ = UINT64_MAX, leader_cmd_tick_ = UINT64_MAX;
  sim::Action leader_action_;
  bool leader_finished_cmd_ = false, leader_finished_ = false;
  uint64_t late_ = 0, late_arrivals_ = 0, missing_ = 0, refused_ = 0, resends_ = 0, leader_missing_ = 0, overruns_ = 0;
  std::vector<float> latency_us_;
  // The hops of about 64 answers a tick, spread over the robots: the world
  // coming to write the reading (the writes before it), the reading reaching
  // the robot (its write, delivery, wake-up), the robot deciding, the answer
  // reaching the world (RecordHops).
  std::array<std::vector<float>, 4> hops_us_;
  uint64_t hops_unknown_ = 0;
  uint64_t hop_stride_ = 1;
  double start_wait_s_ = 0;  // from the world's start until every robot was ready
  bool rejoin_ = false;
  std::string trace_;
  fleet::HistoryLog history_;
};

}  // namespace

}  // namespace shoal::world

namespace shoal::service {

using namespace shoal::world;

template <>
int Service<world::WorldOptions>::Run(std::stop_token stop) {
  options_.params.Validate();
  WorldRunner runner(options_, dds_, std::move(stop));
  return runner.Run();
}

}  // namespace shoal::service
