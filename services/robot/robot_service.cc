#include "services/robot/robot_service.h"

#include "common/control/make_controller.h"
#include "common/base/utc.h"
#include "common/memory/memory_file.h"

#include <algorithm>
#include <atomic>
#include <mutex>
#include <cmath>
#include <map>
#include <memory>
#include <unordered_map>

#include "common/control/network_controller.h"
#include "common/formation/formation.h"
#include "common/memory/recent_memory.h"
#include "services/common/service.h"

namespace shoal::robot {
namespace {

using service::Log;
using service::MonotonicNs;

struct Robot {
  uint32_t id = 0;
  std::string who;  // "robot 3"
  // control layer
  std::unique_ptr<control::Controller> controller;
  std::string controller_kind = "none";
  uint64_t controller_version = 0;
  bool have_interface = false;
  nn::NetworkShape interface;  // of the active network
  // assignment
  bool assigned = false;
  int leader = -1;
  double repel_level = 0, yield_level = 0;
  formation::TreeRepulsion repel{.gain = 0};
  // loop state
  bool answered = false;
  uint64_t answered_tick = 0;
  msg::ActionCommand last_action;
  int64_t last_reading = 0;
  bool world_lost = false;
  // deliberator
  double goal_metric = 0;
  uint64_t refused_controllers = 0, refused_readings = 0;
  std::string message = "starting";
  memory::RecentMemory memory;
  explicit Robot(size_t memory_length) : memory(memory_length) {}
};

// A reading this many ticks behind the last one answered comes from a new world.
constexpr uint64_t kNewWorldTicks = 50;

class RobotHost {
  std::stop_token stop_;  // first: set before the readers whose handlers may check it
 public:
  RobotHost(const RobotOptions& o, transport::Participant& dds, std::stop_token stop)
      : stop_(std::move(stop)),
        o_(o),
        instance_(service::InstanceId()),
        signal_(std::make_shared<transport::Signal>()),
        mine_(transport::RobotFilter::Of(o.ids)),
        action_w_(dds.CreateWriter(transport::topics::kAction)),
        status_w_(dds.CreateWriter(transport::topics::kRobotStatus)) {
    for (uint32_t id : o.ids) {
      auto r = std::make_unique<Robot>(o.memory_length);
      r->id = id;
      r->who = "robot " + std::to_string(id);
      if (o.initial != "none") {
        // Explorers draw from a stream of their own per robot, so hosting
        // robots together or apart changes nothing.
        r->controller = control::MakeController(control::ParseControllerSpec(o.initial), o.body, o.dt, o.settings,
                                                Rng::Derive(o.seed, 0x6374726cULL, id));
        r->controller_kind = o.initial;
      }
      index_[id] = robots_.size();
      robots_.push_back(std::move(r));
    }
    // Readings are answered on the middleware's thread as they arrive (one
    // thread wake-up less per tick); everything else on the main loop.
    sensor_r_ = dds.CreateReader(transport::topics::kSensor,
                                 std::make_shared<transport::Signal>([this] { OnSensorData(); }), &mine_);
    status_r_ = dds.CreateReader(transport::topics::kRobotStatus, signal_, &mine_);
    controller_r_ = dds.CreateReader(transport::topics::kController, signal_, &mine_);
    formation_r_ = dds.CreateReader(transport::topics::kFormation, signal_, &mine_);
    clock_r_ = dds.CreateReader(transport::topics::kWorldClock, signal_);
  }

  ~RobotHost() { sensor_r_ = {}; }  // no handler may run into a half-destroyed host

  int Run() {
    if (const std::string other = FindClaimant(); !other.empty()) {
      Log(Who(), "error: " + other);
      return 2;
    }
    if (!o_.quiet) Log(Who(), "up (" + instance_ + "), waiting for a formation assignment and a controller");
    acting_ = true;
    int64_t last_status = 0;
    while (!stop_.stop_requested()) {
      signal_->WaitFor(std::chrono::milliseconds(20));
      std::lock_guard lock(mu_);
      const int64_t now = MonotonicNs();
      controller_r_.ForEach([&](const msg::Controller& c) { OnController(c); });
      formation_r_.ForEach([&](const msg::FormationAssignment& a) { OnAssignment(a); });
      clock_r_.ForEach([&](const msg::WorldClock& c) {
        if (c.state == msg::WorldState::kFinished && !world_finished_) {
          world_finished_ = true;
          if (!o_.quiet) Log(Who(), "the world finished at tick " + std::to_string(c.tick));
        }
      });
      status_r_.ForEach([&](const msg::RobotStatus&) {});  // only read at start-up
      CheckWorld(now);
      if (now - last_status > static_cast<int64_t>(o_.status_period_s * 1e9)) {
        for (auto& r : robots_) PublishStatus(*r);
        last_status = now;
      }
    }
    std::lock_guard lock(mu_);
    acting_ = false;
    for (auto& r : robots_) {
      r->message = "shut down";
      PublishStatus(*r);
    }
    return SaveMemories();
  }

  // On the way out, each robot's recent memory goes to a file (if asked):
  // "{id}" in the path is the robot's id; several robots without it get
  // "-ID" before the extension. A failure is reported and makes the exit
  // status non-zero, but the other robots' files are still written.
  int SaveMemories() {
    if (o_.memory_out.empty()) return 0;
    int status = 0;
    for (auto& r : robots_) {
      std::string path = o_.memory_out;
      const std::string id = std::to_string(r->id);
      if (const size_t at = path.find("{id}"); at != std::string::npos) {
        path.replace(at, 4, id);
      } else if (robots_.size() > 1) {
        const size_t dot = path.rfind('.');
        path = dot == std::string::npos || dot < path.rfind('/') + 1 ? path + "-" + id
                                                                    : path.substr(0, dot) + "-" + id + path.substr(dot);
      }
      memory::MemoryFile m;
      m.header = {r->id, r->controller_kind + (r->controller_version ? " v" + std::to_string(r->controller_version) : ""),
                  o_.scenario, o_.seed, o_.dt, NowUtc(), "shoal-robot"};
      m.pairs = r->memory.Snapshot();
      try {
        memory::SaveMemory(path, m);
        if (!o_.quiet) Log(r->who, "recent memory (" + std::to_string(m.pairs.size()) + " pairs) saved to " + path);
      } catch (const std::exception& e) {
        Log(r->who, std::string("error: cannot save the recent memory: ") + e.what());
        status = 1;
      }
    }
    return status;
  }

  void OnSensorData() {
    std::lock_guard lock(mu_);
    if (!acting_) return;  // still checking for a twin, or shut down (checked under the lock: see Run)
    const int64_t now = MonotonicNs();
    try {
      sensor_r_.ForEach([&](const msg::SensorReading& s) { OnReading(s, now); });
    } catch (const std::exception& e) {
      // This runs on the middleware's thread: an escaping exception would end the process.
      Log(Who(), std::string("error answering a reading: ") + e.what());
    }
  }

 private:
  std::string Who() const {
    if (robots_.size() == 1) return robots_[0]->who;
    return "robots " + std::to_string(o_.ids.front()) + ".." + std::to_string(o_.ids.back());
  }

  Robot* Find(uint32_t id) {
    auto it = index_.find(id);
    return it == index_.end() ? nullptr : robots_[it->second].get();
  }

  // Two processes must not drive one robot: listen for another's heartbeat
  // first. Discovery takes time on a loaded machine, so once any status
  // writer has matched, listen for a few more of its heartbeat periods.
  std::string FindClaimant() {
    const int64_t start = MonotonicNs();
    int64_t end = start + static_cast<int64_t>(o_.claim_wait_s * 1e9);
    const int64_t after_match = static_cast<int64_t>(4 * o_.status_period_s * 1e9) + 500'000'000;
    int matched = 0;
    std::string found;
    while (found.empty() && MonotonicNs() < end && !stop_.stop_requested()) {
      signal_->WaitFor(std::chrono::milliseconds(20));
      if (const int m = status_r_.matched(); m > matched) {
        matched = m;
        end = std::max(end, MonotonicNs() + after_match);
      }
      status_r_.ForEach([&](const msg::RobotStatus& s) {
        if (found.empty() && Find(s.robot_id) != nullptr && s.instance != instance_ && s.message != "shut down")
          found = "robot " + std::to_string(s.robot_id) + " is already running as " + s.instance +
                  " (its status is on the robot_status topic); refusing to start a second one";
      });
    }
    // What arrived meanwhile is still wanted (transient-local assignment and controller).
    return found;
  }

  void OnController(const msg::Controller& c) {
    Robot* r = Find(c.robot_id);
    if (r == nullptr) return;
    if (c.version == r->controller_version && r->controller_kind == "network") return;  // already active
    auto refuse = [&](const std::string& why) {
      ++r->refused_controllers;
      r->message = "refused controller v" + std::to_string(c.version) + ": " + why + "; keeping " +
                   r->controller_kind + " v" + std::to_string(r->controller_version);
      Log(r->who, r->message);
    };
    if (c.version < r->controller_version) return refuse("older than the active one");
    std::shared_ptr<const nn::Network> net;
    try {
      net = std::make_shared<const nn::Network>(service::FromWire(c));
    } catch (const std::exception& e) {
      return refuse(e.what());
    }
    const nn::NetworkShape& s = net->shape();
    if (o_.history > 0 && s.history != o_.history)
      return refuse("history " + std::to_string(s.history) + ", this robot reads " + std::to_string(o_.history));
    if (o_.output_kind && s.output_kind != *o_.output_kind) {
      const auto name = [](nn::OutputKind k) { return k == nn::OutputKind::kWinnerTakeAll ? "winner-take-all" : "continuous"; };
      return refuse(std::string("outputs are ") + name(s.output_kind) + ", this robot expects " + name(*o_.output_kind));
    }
    if (r->have_interface && !r->interface.SameInterface(s))
      return refuse("shape " + std::to_string(s.inputs) + " in/" + std::to_string(s.history) + " history/" +
                    std::to_string(s.outputs) + " out does not match the active " + std::to_string(r->interface.inputs) +
                    "/" + std::to_string(r->interface.history) + "/" + std::to_string(r->interface.outputs));
    std::unique_ptr<control::Controller> next;
    try {
      next = std::make_unique<control::NetworkController>(net, o_.body);
    } catch (const std::exception& e) {
      return refuse(e.what());
    }
    r->controller = std::move(next);  // the swap happens between two readings
    r->controller_kind = "network";
    r->controller_version = c.version;
    r->interface = s;
    r->have_interface = true;
    r->message = "controller v" + std::to_string(c.version) + " (" + (c.learner.empty() ? "?" : c.learner) + ") active";
    if (!o_.quiet) Log(r->who, r->message);
  }

  void OnAssignment(const msg::FormationAssignment& a) {
    Robot* r = Find(a.robot_id);
    if (r == nullptr) return;
    r->assigned = true;
    r->leader = a.leader_id;
    r->repel_level = a.repel_level;
    r->repel.gain = a.repel_gain;
    r->repel.bearing_gain = a.repel_bearing_gain;
    r->repel.yield_tie = a.repel_yield_tie > 0 ? a.repel_yield_tie : formation::TreeRepulsion{}.yield_tie;
    r->yield_level = a.repel_yield_level;
    if (!o_.quiet) Log(r->who, "follows robot " + std::to_string(a.leader_id));
  }

  void OnReading(const msg::SensorReading& s, int64_t now) {
    Robot* r = Find(s.robot_id);
    if (r == nullptr) return;
    if (r->answered && s.tick == r->answered_tick) {
      action_w_.Write(r->last_action);  // the world did not hear us: same answer again
      return;
    }
    // Far behind what we answered: a new world started from tick 0. Otherwise stale.
    if (r->answered && s.tick + kNewWorldTicks < r->answered_tick) {
      r->answered = false;
      r->message = "a new world started (tick " + std::to_string(s.tick) + " after " +
                   std::to_string(r->answered_tick) + ")";
      Log(r->who, r->message);
      if (r->controller) r->controller->Reset();
      // What it lived in the old world is another episode: a memory keeps one,
      // in time order.
      r->memory.Clear();
    }
    if (r->answered && s.tick < r->answered_tick) return;
    r->last_reading = now;
    if (r->world_lost) {
      r->world_lost = false;
      r->message = "world back at tick " + std::to_string(s.tick);
      Log(r->who, r->message);
    }
    msg::ActionCommand a;
    a.robot_id = r->id;
    a.tick = s.tick;
    a.sensor_stamp_ns = s.stamp_ns;
    a.controller_version = r->controller_version;
    bool finite = std::isfinite(s.left) && std::isfinite(s.right);
    for (const auto& n : s.neighbours) finite = finite && std::isfinite(n.left) && std::isfinite(n.right);
    if (!finite || !r->controller || !r->assigned) {
      if (!finite) {
        ++r->refused_readings;
        r->message = "refused a non-finite reading at tick " + std::to_string(s.tick);
      }
      // Hold still (no controller) or keep doing the last thing (bad reading).
      a.kind = r->controller && r->answered ? r->last_action.kind : msg::ActionKind::kStop;
      a.turn = r->controller && r->answered ? r->last_action.turn : 0;
      a.speed = r->controller && r->answered ? r->last_action.speed : 0;
    } else {
      sim::Action act = r->controller->Act({s.left, s.right});
      if (!s.neighbours.empty() && (r->repel.gain > 0 || r->yield_level > 0)) {
        siblings_.clear();
        for (const auto& n : s.neighbours) siblings_.push_back({n.left, n.right});
        act.turn += formation::RepelTurn(siblings_, r->repel_level, r->repel, o_.body.max_turn_per_step);
        act.speed *= formation::YieldSpeed(siblings_, r->yield_level, r->repel);
      }
      a.kind = msg::ActionKind::kContinuous;
      a.turn = act.turn;
      a.speed = act.speed;
      a.discrete = memory::DiscreteAction(act.turn, 1e-9);
      r->memory.Record({.left = s.left, .intensity = 0.5 * (s.left + s.right), .right = s.right,
                        .action = a.discrete, .turn = act.turn, .speed = act.speed, .tick = s.tick,
                        .time = static_cast<double>(s.tick) * o_.dt});
      r->goal_metric += 0.01 * (0.5 * (s.left + s.right) - r->goal_metric);
    }
    action_w_.Write(a);
    r->last_action = a;
    r->answered = true;
    r->answered_tick = s.tick;
  }

  void CheckWorld(int64_t now) {
    for (auto& r : robots_) {
      if (r->last_reading == 0 || r->world_lost) continue;
      if (now - r->last_reading > static_cast<int64_t>(o_.world_timeout_s * 1e9)) {
        r->world_lost = true;
        msg::ActionCommand stop = r->last_action;
        stop.kind = msg::ActionKind::kStop;
        stop.turn = stop.speed = 0;
        action_w_.Write(stop);
        r->message = world_finished_ ? "the world finished; stopped"
                                     : "world lost: no sensor reading for " + std::to_string(o_.world_timeout_s) +
                                           " s; stopped";
        Log(r->who, r->message);
      }
    }
  }

  void PublishStatus(const Robot& r) {
    msg::RobotStatus s;
    s.robot_id = r.id;
    s.instance = instance_;
    s.tick = r.answered_tick;
    s.controller = r.controller ? r.controller_kind : "none";
    s.controller_version = r.controller_version;
    s.has_assignment = r.assigned;
    s.leader_id = r.leader;
    s.goal_metric = r.goal_metric;
    s.observer = r.world_lost || !r.controller ? msg::ObserverState::kWaiting : msg::ObserverState::kWatching;
    s.refused_controllers = r.refused_controllers;
    s.refused_readings = r.refused_readings;
    s.memory_size = static_cast<uint32_t>(r.memory.size());
    s.message = r.message;
    status_w_.Write(s);
  }

  const RobotOptions& o_;
  std::string instance_;
  std::shared_ptr<transport::Signal> signal_;
  transport::RobotFilter mine_;  // this process reads only its robots' samples
  transport::Writer<msg::ActionCommand> action_w_;
  transport::Writer<msg::RobotStatus> status_w_;
  std::mutex mu_;                // robots_ and the readers' draining
  std::atomic<bool> acting_{false};
  transport::Reader<msg::SensorReading> sensor_r_;
  transport::Reader<msg::RobotStatus> status_r_;
  transport::Reader<msg::Controller> controller_r_;
  transport::Reader<msg::FormationAssignment> formation_r_;
  transport::Reader<msg::WorldClock> clock_r_;
  std::vector<std::unique_ptr<Robot>> robots_;
  std::unordered_map<uint32_t, size_t> index_;
  std::vector<sim::SensorReading> siblings_;
  bool world_finished_ = false;
};

}  // namespace

}  // namespace shoal::robot

namespace shoal::service {

using namespace shoal::robot;

template <>
int Service<robot::RobotOptions>::Run(std::stop_token stop) {
  RobotHost host(options_, dds_, std::move(stop));
  return host.Run();
}

}  // namespace shoal::service
