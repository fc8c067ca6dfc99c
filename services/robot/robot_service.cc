#include "services/robot/robot_service.h"

#include <unistd.h>

#include "common/control/make_controller.h"
#include "common/base/utc.h"
#include "common/memory/memory_file.h"

#include <algorithm>
#include <atomic>
#include <mutex>
#include <cmath>
#include <map>
#include <memory>
#include <thread>
#include <unordered_map>

#include "common/base/parallel.h"
#include "common/base/text.h"
#include "common/control/network_controller.h"
#include "common/formation/formation.h"
#include "common/learn/registry.h"
#include "common/fleet/history.h"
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
  int64_t last_status = 0;  // monotonic ns of its last periodic status slot
  bool world_lost = false;
  // sequencer
  std::shared_ptr<const nn::Network> network;  // the active one (null: the initial controller)
  struct Previous {
    bool valid = false;
    std::shared_ptr<const nn::Network> network;  // null: the initial controller
    uint64_t version = 0;
    std::string kind;
  } previous;                 // what a rollback returns to
  uint64_t max_version = 0;   // the newest version seen or given: the robot numbers its controllers
  struct Staged {
    msg::Controller wire;
    std::shared_ptr<const nn::Network> network;
  };
  std::optional<Staged> staged;  // lockstep: takes effect at its effective_tick
  // deliberator
  std::unique_ptr<anytime::Deliberator> delib;
  std::unique_ptr<observer::RobotGraph> graph;  // the graph observer
  std::unique_ptr<control::Controller> parked;  // the controller while the explorer records
  struct Ask {
    msg::LearnRequest request;
    msg::RecentMemory memory;  // empty for a rollback's re-issue
    bool acked = false, resolved = false;
    bool end_recorded = false;  // its "ended" is in the history
    int64_t last_sent = 0;
    std::string worker;
  };
  std::optional<Ask> ask;      // learning under way
  std::optional<Ask> restore;  // a rollback, made durable through the farm
  std::optional<msg::SensorReading> held;  // lockstep: held until a promised controller is here
  int64_t held_since = 0;
  bool onboard_due = false;
  uint64_t onboard_version = 0;
  std::vector<memory::SensorActionPair> onboard_pairs;
  uint32_t seq = 0, noticed = 0, kept = 0, rolled_back = 0, learned_onboard = 0;
  bool status_due = false;  // something notable since the last status
  struct Judged {
    uint64_t version = 0, tick = 0;
    bool kept = false;
    double level = 0, baseline = 0;
  } judged;  // the last probation's result, for the farm
  uint64_t last_request_id = 0;
  uint64_t refused_controllers = 0, refused_readings = 0;
  bool refusing_readings = false;  // the last reading was refused: a run of them is one history event
  std::string message = "starting";
  memory::RecentMemory memory;
  explicit Robot(size_t memory_length) : memory(memory_length) {}
};

// A claimed robot that found a twin running its id (see Run).
constexpr int kExitTwin = 3;

// A reading this many ticks behind the last one answered comes from a new world.
constexpr uint64_t kNewWorldTicks = 50;

class RobotHost {
  std::stop_token stop_;  // first: set before the readers whose handlers may check it
 public:
  // `instance`: the claimant's, when the id came from a claim (its status
  // must name the instance the claim did); `claimed`: the claim already
  // listened for a twin.
  RobotHost(const RobotOptions& o, transport::Participant& dds, std::stop_token stop, std::string instance = {},
            bool claimed = false)
      : stop_(std::move(stop)),
        o_(o),
        instance_(instance.empty() ? service::InstanceId() : std::move(instance)),
        claimed_(claimed),
        history_(o.event_log, "robot", instance_),
        signal_(std::make_shared<transport::Signal>()),
        mine_(transport::RobotFilter::Of(o.ids)),
        batch_host_(o.batch && !o.ids.empty() ? *std::min_element(o.ids.begin(), o.ids.end()) : 0),
        action_w_(dds.CreateWriter(transport::topics::kAction)),
        status_w_(dds.CreateWriter(transport::topics::kRobotStatus)),
        memory_w_(dds.CreateWriter(transport::topics::kMemory)),
        request_w_(dds.CreateWriter(transport::topics::kLearnRequest)),
        // Request ids stay unique across restarts: the start time's ms and the pid, mixed into 20 bits.
        boot_((static_cast<uint64_t>(service::NowNs() / 1'000'000) ^ (static_cast<uint64_t>(getpid()) << 7)) & 0xfffff) {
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
      r->delib = std::make_unique<anytime::Deliberator>(o.anytime, o.dt);
      r->graph = std::make_unique<observer::RobotGraph>(o.graph, o.dt, o.body.max_turn_per_step);
      index_[id] = robots_.size();
      robots_.push_back(std::move(r));
    }
    // Readings are answered on the middleware's thread as they arrive (one
    // thread wake-up less per tick); everything else on the main loop.
    sensor_r_ = dds.CreateReader(transport::topics::kSensor,
                                 std::make_shared<transport::Signal>([this] { OnSensorData(); }), &mine_);
    if (batch_host_ > 0) {
      const transport::RobotFilter host = transport::RobotFilter::Of({batch_host_});
      action_batch_w_ = dds.CreateWriter(transport::topics::kActionBatch);
      sensor_batch_r_ = dds.CreateReader(transport::topics::kSensorBatch,
                                         std::make_shared<transport::Signal>([this] { OnSensorBatchData(); }), &host);
    }
    status_r_ = dds.CreateReader(transport::topics::kRobotStatus, signal_, &mine_);
    controller_r_ = dds.CreateReader(transport::topics::kController, signal_, &mine_);
    formation_r_ = dds.CreateReader(transport::topics::kFormation, signal_, &mine_);
    clock_r_ = dds.CreateReader(transport::topics::kWorldClock, signal_);
    learn_r_ = dds.CreateReader(transport::topics::kLearnStatus, signal_, &mine_);
  }

  ~RobotHost() {  // no handler may run into a half-destroyed host
    sensor_r_ = {};
    sensor_batch_r_ = {};
  }

  int Run() {
    if (const std::string other = claimed_ ? std::string() : FindClaimant(); !other.empty()) {
      Log(Who(), "error: " + other);
      return 2;
    }
    if (!o_.quiet) Log(Who(), "up (" + instance_ + "), waiting for a formation assignment and a controller");
    for (auto& r : robots_) Record(*r, "start", 0);
    acting_ = true;
    const int64_t started = MonotonicNs();
    // A host's robots report spread over the period, not all in one burst,
    // and a host of many robots stretches the period to keep its rate at
    // status_rate_cap: the world and the console take any status of a batched
    // host as the heartbeat of all its robots.
    const double per_robot_s =
        batch_host_ > 0 ? std::max(o_.status_period_s, static_cast<double>(robots_.size()) / o_.status_rate_cap)
                        : o_.status_period_s;
    const auto period = static_cast<int64_t>(per_robot_s * 1e9);
    for (size_t i = 0; i < robots_.size(); ++i)
      robots_[i]->last_status = started - period + period * static_cast<int64_t>(i) / static_cast<int64_t>(robots_.size());
    int64_t world_heard = 0;
    while (!stop_.stop_requested()) {
      signal_->WaitFor(std::chrono::milliseconds(20));
      std::unique_lock lock(mu_);
      const int64_t now = MonotonicNs();
      controller_r_.ForEach([&](const msg::Controller& c) { OnController(c); });
      formation_r_.ForEach([&](const msg::FormationAssignment& a) { OnAssignment(a); });
      clock_r_.ForEach([&](const msg::WorldClock& c) {
        world_heard = now;
        lockstep_ = c.mode == msg::ClockMode::kLockstep;
        if (c.state == msg::WorldState::kFinished && !world_finished_) {
          world_finished_ = true;
          if (!o_.quiet) Log(Who(), "the world finished at tick " + std::to_string(c.tick));
        }
      });
      // A claimed id can still meet a twin that discovery hid during the
      // claim: the younger process gives way, and its container (restart:
      // on-failure) claims again.
      bool twin = false;
      status_r_.ForEach([&](const msg::RobotStatus& s) {
        if (claimed_ && !twin && s.instance != instance_ && s.message != "shut down" &&
            fleet::StartedBefore(s.instance, instance_) && Find(s.robot_id) != nullptr) {
          twin = true;
          Log(Who(), "error: " + s.instance + ", older, runs this robot too; giving way (exit 3)");
        }
      });
      if (twin) {
        acting_ = false;
        return kExitTwin;
      }
      learn_r_.ForEach([&](const msg::LearnStatus& st) { OnLearnStatus(st); });
      for (auto& r : robots_) {
        RecordEnd(*r, r->ask);
        RecordEnd(*r, r->restore);
        SendAsks(*r, now);
        CheckHold(*r, now);
        ReleaseHeld(*r, now);
      }
      CheckWorld(now);
      // A claimed robot joins again with the id it holds (RobotOptions::held).
      if (o_.rejoin_s > 0 && (!claimed_ || o_.held) && now - started > static_cast<int64_t>(o_.rejoin_s * 1e9) &&
          std::all_of(robots_.begin(), robots_.end(), [](const auto& r) { return r->last_reading == 0; })) {
        const bool world_silent = now - world_heard > static_cast<int64_t>(o_.rejoin_s * 1e9);
        const bool unassigned =
            std::any_of(robots_.begin(), robots_.end(), [](const auto& r) { return !r->assigned || !r->controller; });
        if (world_silent || unassigned) {
          Log(Who(), std::string(world_silent ? "no world heard" : "no assignment and controller") + " for " +
                         Fixed(o_.rejoin_s, 1) +
                         " s before the first reading: joining again on a new participant (a secure pair Fast DDS "
                         "never matched is shaken hands anew)");
          acting_ = false;
          return service::kExitRejoin;
        }
      }
      // Periodically, and soon after anything notable: a probation in a fast
      // lockstep run can be over before the next period.
      // The periodic slots keep the spread they started with, whatever
      // notable statuses go between: a thousand robots assigned at once used
      // to share one slot, so their host fell silent for the whole period
      // and the world took all of them for gone.
      for (auto& r : robots_) {
        const bool periodic = now - r->last_status >= period;
        if (periodic) r->last_status = now - r->last_status >= 2 * period ? now : r->last_status + period;
        if (r->status_due || periodic) statuses_.push_back(StatusOf(*r));
      }
      // Written without the lock: a thousand robots' statuses take a DDS
      // write each, which would hold up the answers to their readings (it
      // made a real-time tick's p99 57 ms at 1 000 hosted robots). Before
      // any onboard learning, which reports on its own while it runs.
      lock.unlock();
      for (const msg::RobotStatus& st : statuses_) status_w_.Write(st);
      statuses_.clear();
      lock.lock();
      for (auto& r : robots_)
        if (r->onboard_due) LearnOnboard(*r, lock);
    }
    std::lock_guard lock(mu_);
    acting_ = false;
    for (auto& r : robots_) {
      RecordEnd(*r, r->ask);
      RecordEnd(*r, r->restore);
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

  // A host's robots' readings in one sample: answered in one sample too.
  void OnSensorBatchData() {
    std::lock_guard lock(mu_);
    if (!acting_) return;
    const int64_t now = MonotonicNs();
    try {
      sensor_batch_r_.ForEach([&](const msg::SensorBatch& b) {
        answers_.host_id = batch_host_;
        answers_.tick = b.tick;
        answers_.actions.clear();
        collecting_ = true;
        for (const msg::SensorReading& s : b.readings) OnReading(s, now);
        collecting_ = false;
        if (!answers_.actions.empty()) {
          const int64_t answered = MonotonicNs();
          for (msg::ActionCommand& a : answers_.actions) a.answered_ns = answered;
          action_batch_w_.Write(answers_);
        }
      });
    } catch (const std::exception& e) {
      collecting_ = false;
      Log(Who(), std::string("error answering a batch of readings: ") + e.what());
    }
  }

  // Into this host's batch while one is answered, else on the robot's own topic.
  void Answer(msg::ActionCommand a) {
    if (collecting_) {
      answers_.actions.push_back(a);
    } else {
      a.answered_ns = MonotonicNs();
      action_w_.Write(a);
    }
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

  std::string Misfit(const Robot& r, const nn::NetworkShape& s) const {
    if (o_.history > 0 && s.history != o_.history)
      return "history " + std::to_string(s.history) + ", this robot reads " + std::to_string(o_.history);
    if (o_.output_kind && s.output_kind != *o_.output_kind) {
      const auto name = [](nn::OutputKind k) { return k == nn::OutputKind::kWinnerTakeAll ? "winner-take-all" : "continuous"; };
      return std::string("outputs are ") + name(s.output_kind) + ", this robot expects " + name(*o_.output_kind);
    }
    if (r.have_interface && !r.interface.SameInterface(s))
      return "shape " + std::to_string(s.inputs) + " in/" + std::to_string(s.history) + " history/" +
             std::to_string(s.outputs) + " out does not match the active " + std::to_string(r.interface.inputs) + "/" +
             std::to_string(r.interface.history) + "/" + std::to_string(r.interface.outputs);
    return "";
  }

  void Record(const Robot& r, const char* event, uint64_t version, uint64_t request = 0, std::string detail = {},
              std::string worker = {}) {
    history_.Record({.event = event, .who = r.who, .worker = std::move(worker), .detail = std::move(detail),
                     .robot = r.id, .version = version, .request = request});
  }
  // An acknowledged request ends once, in the history, however it ended:
  // answered, failed, given up, or (`dropped`) replaced or forgotten.
  void RecordEnd(const Robot& r, std::optional<Robot::Ask>& a, const char* dropped = nullptr) {
    if (!a || !a->acked || a->end_recorded || (!a->resolved && dropped == nullptr)) return;
    a->end_recorded = true;
    Record(r, "ended", 0, a->request.request_id, a->resolved ? "" : dropped);
  }

  void Note(Robot& r, const std::string& message) {
    r.message = message;
    r.status_due = true;
    if (!o_.quiet) Log(r.who, message);
  }

  void OnController(const msg::Controller& c) {
    Robot* r = Find(c.robot_id);
    if (r == nullptr) return;
    r->max_version = std::max(r->max_version, c.version);
    if (c.version == r->controller_version && r->controller_kind == "network") return;  // already active
    if (r->staged && r->staged->wire.version == c.version) return;                        // already staged
    auto refuse = [&](const std::string& why) {
      ++r->refused_controllers;
      r->message = "refused controller v" + std::to_string(c.version) + ": " + why + "; keeping " +
                   r->controller_kind + " v" + std::to_string(r->controller_version);
      Log(r->who, r->message);
      Record(*r, "refused", c.version, c.request_id, why);
      // The answer to the request under way does not fit: the request is over.
      if (r->ask && c.request_id != 0 && r->ask->request.request_id == c.request_id && !r->ask->resolved) {
        r->ask->resolved = r->ask->acked = true;
        r->delib->GaveUp(r->held ? r->held->tick : r->answered_tick);
      }
    };
    if (c.version < r->controller_version) return refuse("older than the active one");
    std::shared_ptr<const nn::Network> net;
    try {
      net = std::make_shared<const nn::Network>(service::FromWire(c));
    } catch (const std::exception& e) {
      return refuse(e.what());
    }
    if (const std::string why = Misfit(*r, net->shape()); !why.empty()) return refuse(why);
    if (r->ask && r->ask->request.request_id == c.request_id && c.request_id != 0) r->ask->resolved = r->ask->acked = true;
    // Lockstep: the controller takes effect at the tick it names, however early it came.
    if (c.effective_tick > 0 && lockstep_ && (!r->answered || c.effective_tick > r->answered_tick)) {
      r->staged = Robot::Staged{c, net};
      Note(*r, "controller v" + std::to_string(c.version) + " (" + c.learner + ") staged for tick " +
                   std::to_string(c.effective_tick));
      return;
    }
    Install(*r, net, c.version, c.learner.empty() ? "?" : c.learner, r->answered_tick, c.request_id);
  }

  // The swap happens between two readings; a controller replacing another
  // runs on probation.
  void Install(Robot& r, std::shared_ptr<const nn::Network> net, uint64_t version, const std::string& learner,
               uint64_t tick, uint64_t request = 0) {
    std::unique_ptr<control::Controller> next;
    try {
      next = std::make_unique<control::NetworkController>(net, o_.body);
    } catch (const std::exception& e) {
      ++r.refused_controllers;
      Record(r, "refused", version, request, e.what());
      Note(r, "refused controller v" + std::to_string(version) + ": " + e.what());
      r.delib->GaveUp(tick);
      return;
    }
    const bool had = r.controller != nullptr;
    // During a probation the one to go back to is still the vetted one.
    if (had && r.delib->phase() != anytime::Phase::kProbation)
      r.previous = {true, r.network, r.controller_version, r.controller_kind};
    if (r.ask) r.ask->resolved = true;  // whatever it asked for, a newer controller runs now
    r.parked.reset();  // an explorer's recording ends with a new controller
    r.controller = std::move(next);
    r.network = std::move(net);
    r.controller_kind = "network";
    r.controller_version = version;
    r.max_version = std::max(r.max_version, version);
    r.interface = r.network->shape();
    r.have_interface = true;
    r.delib->Applied(tick, had);
    r.graph->Restart(tick);
    Record(r, "applied", version, request);
    const bool probation = r.delib->phase() == anytime::Phase::kProbation;
    Note(r, "controller v" + std::to_string(version) + " (" + learner + ") active at tick " + std::to_string(tick) +
                (probation ? ", on probation for " + std::to_string(o_.anytime.probation_s) + " s" : ""));
  }

  void OnAssignment(const msg::FormationAssignment& a) {
    Robot* r = Find(a.robot_id);
    if (r == nullptr) return;
    // Said at once: a batched host's next periodic status may be 20 s away.
    r->status_due = r->status_due || !r->assigned || r->leader != a.leader_id;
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
      Answer(r->last_action);  // the world did not hear us: same answer again
      return;
    }
    // Far behind what we answered: a new world started from tick 0. Otherwise stale.
    if (r->answered && s.tick + kNewWorldTicks < r->answered_tick) {
      r->answered = false;
      r->message = "a new world started (tick " + std::to_string(s.tick) + " after " +
                   std::to_string(r->answered_tick) + ")";
      Log(r->who, r->message);
      if (r->parked) r->controller = std::move(r->parked);
      if (r->controller) r->controller->Reset();
      // What it lived in the old world is another episode: a memory keeps one,
      // in time order; the deliberator's ticks start again too.
      r->memory.Clear();
      r->delib->Reset();
      r->graph->Restart(s.tick);
      r->held.reset();
      r->staged.reset();
      RecordEnd(*r, r->ask, "dropped: a new world");
      r->ask.reset();
      r->onboard_due = false;
    }
    if (r->answered && s.tick < r->answered_tick) return;
    r->last_reading = now;
    if (MustHold(*r, s.tick)) {
      if (!r->held) {
        r->held = s;
        r->held_since = now;
        Note(*r, "holding tick " + std::to_string(s.tick) + " for " +
                     (r->onboard_due ? std::string("onboard learning") : "request " + std::to_string(r->ask->request.request_id)));
      }
      return;
    }
    if (r->staged && s.tick >= r->staged->wire.effective_tick) {
      Robot::Staged st = std::move(*r->staged);
      r->staged.reset();
      Install(*r, st.network, st.wire.version, st.wire.learner, s.tick, st.wire.request_id);
    }
    if (r->world_lost) {
      r->world_lost = false;
      r->message = "world back at tick " + std::to_string(s.tick);
      Log(r->who, r->message);
    }
    msg::ActionCommand a;
    a.robot_id = r->id;
    a.tick = s.tick;
    a.sensor_stamp_ns = s.stamp_ns;
    a.received_ns = now;
    a.controller_version = r->controller_version;
    bool finite = std::isfinite(s.left) && std::isfinite(s.right);
    for (const auto& n : s.neighbours) finite = finite && std::isfinite(n.left) && std::isfinite(n.right);
    const bool was_refusing = r->refusing_readings;
    r->refusing_readings = !finite;
    if (!finite || !r->controller || !r->assigned) {
      if (!finite) {
        ++r->refused_readings;
        r->message = "refused a non-finite reading at tick " + std::to_string(s.tick);
        if (!was_refusing)
          Record(*r, "reading_refused", r->controller_version, 0,
                 "non-finite from tick " + std::to_string(s.tick) + "; " + std::to_string(r->refused_readings) +
                     " refused so far");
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
    }
    Answer(a);
    r->last_action = a;
    r->answered = true;
    r->answered_tick = s.tick;
    if (finite && r->controller && r->assigned) Deliberate(*r, s);
  }

  // Lockstep: a tick is not answered while a controller promised for it is
  // still being learned, so that the run does not depend on the farm's speed.
  bool MustHold(const Robot& r, uint64_t tick) const {
    if (!lockstep_) return false;
    if (r.onboard_due) return true;
    return r.ask && !r.ask->resolved && r.ask->request.effective_tick > 0 && tick >= r.ask->request.effective_tick;
  }

  void Deliberate(Robot& r, const msg::SensorReading& s) {
    if (o_.graph.enabled) {
      const observer::RobotGraph::Event e =
          r.graph->Update(r.memory[r.memory.size() - 1], [&](uint64_t from) { return MemorySince(r, from); });
      if (!e.message.empty()) Note(r, e.message);
      if (e.crossed) {
        const observer::Observation& ob = r.graph->observer()->last();
        const std::string why = "surprise rate " + Fixed(ob.surprise_rate, 3) + " above " +
                                Fixed(o_.graph.observer.surprise_threshold, 3) + " at tick " + std::to_string(s.tick);
        r.status_due = true;
        // The goal metric still takes this tick's reading below: recording now, it notices nothing more.
        if (o_.graph.notice && r.delib->Notice(s.tick, why) == anytime::Step::kNoticed)
          Carry(r, anytime::Step::kNoticed, s.tick, why, "a surprise");
        else
          Note(r, "surprised: " + why);
      }
    }
    const anytime::Step step = r.delib->OnReading(s.tick, s.left, s.right);
    Carry(r, step, s.tick, r.delib->last_reason());
  }

  // Carries out what the deliberator asked for; `noticed` names what a kNoticed noticed.
  void Carry(Robot& r, anytime::Step step, uint64_t tick, const std::string& why, const char* noticed = "goal failure") {
    switch (step) {
      case anytime::Step::kNone: return;
      case anytime::Step::kNoticed:
        ++r.noticed;
        Note(r, std::string("noticed ") + noticed + " at tick " + std::to_string(tick) + " (" + why + "); recording" +
                    (o_.anytime.explore ? " with the purposeful explorer" : ""));
        if (o_.anytime.explore) {
          r.parked = std::move(r.controller);
          r.graph->Restart(tick);  // a graph of the explorer's behaviour would be no use to the controller
          r.controller = control::MakeController(control::ParseControllerSpec("purposeful"), o_.body, o_.dt, o_.settings,
                                                 Rng::Derive(o_.seed, 0x6578706cULL, r.id * 4096ull + r.noticed));
        }
        return;
      case anytime::Step::kAsk: return Ask(r, tick);
      case anytime::Step::kLearnOnboard:
        Note(r, why + ": learning onboard (" + o_.anytime.onboard_learner + ")");
        return StartOnboard(r, tick);
      case anytime::Step::kKeep:
        Judge(r, tick, true);
        ++r.kept;
        r.previous.valid = false;
        Record(r, "kept", r.controller_version);
        Note(r, "kept v" + std::to_string(r.controller_version) + " at tick " + std::to_string(tick) +
                    " after probation: " + why);
        return;
      case anytime::Step::kRollBack:
        Judge(r, tick, false);
        return RollBack(r, tick, why);
      case anytime::Step::kGaveUp:
        if (r.ask) r.ask->resolved = true;
        Note(r, why + " (no onboard fallback)");
        return;
    }
  }

  std::vector<memory::SensorActionPair> MemorySince(const Robot& r, uint64_t tick) const {
    std::vector<memory::SensorActionPair> pairs;
    for (size_t i = 0; i < r.memory.size(); ++i)
      if (r.memory[i].tick >= tick) pairs.push_back(r.memory[i]);
    return pairs;
  }

  void Ask(Robot& r, uint64_t tick) {
    if (r.parked) {
      r.controller = std::move(r.parked);
      r.graph->Restart(tick);
    }
    Robot::Ask a;
    ++r.seq;
    msg::LearnRequest& q = a.request;
    q.robot_id = r.id;
    // Unique across restarts (the boot's seconds), numbered within one.
    q.request_id = (uint64_t{r.id} << 40) | (boot_ << 20) | r.seq;
    q.memory_id = q.request_id;
    q.algorithm = o_.anytime.learner;
    q.parameters = o_.anytime.learner_parameters;
    q.seed = Rng::Derive(o_.seed, 0x6c726e71ULL, r.id * 65536ull + r.seq).NextU64() >> 11;
    q.version = ++r.max_version;
    q.base_version = r.controller_version;
    q.effective_tick = lockstep_ ? tick + static_cast<uint64_t>(std::llround(o_.anytime.lockstep_delay_s / o_.dt)) : 0;
    memory::MemoryFile m;
    m.header.robot = r.id;
    m.pairs = MemorySince(r, r.delib->record_start_tick());
    a.memory = service::ToWire(m, q.memory_id, r.controller_version);
    r.last_request_id = q.request_id;
    r.delib->Asked(tick);
    Note(r, "asking the farm: request " + std::to_string(q.request_id) + " (" + q.algorithm + ", " +
                std::to_string(m.pairs.size()) + " pairs since tick " + std::to_string(r.delib->record_start_tick()) +
                ") for v" + std::to_string(q.version) +
                (q.effective_tick ? ", to take effect at tick " + std::to_string(q.effective_tick) : ""));
    RecordEnd(r, r.ask, "replaced by a newer request");
    Record(r, "uploaded", 0, a.request.request_id);
    r.ask = std::move(a);
  }

  void StartOnboard(Robot& r, uint64_t tick) {
    r.onboard_due = true;
    r.onboard_version = ++r.max_version;  // newer than whatever the farm may still push for the request
    if (r.ask) {
      r.ask->resolved = true;
      r.onboard_pairs.clear();
      for (const auto& p : r.ask->memory.pairs)
        r.onboard_pairs.push_back({.left = p.left, .intensity = p.intensity, .right = p.right, .action = p.action,
                                   .turn = p.turn, .speed = p.speed, .tick = p.tick,
                                   .time = static_cast<double>(p.tick) * o_.dt});
    } else {
      r.onboard_pairs = MemorySince(r, r.delib->record_start_tick());
    }
    r.delib->LearningOnboard(tick);
  }

  // The learning runs without the lock, so that readings go on being answered
  // in real time; in lockstep the next reading is held until it is done.
  void LearnOnboard(Robot& r, std::unique_lock<std::mutex>& lock) {
    std::vector<memory::SensorActionPair> pairs = std::move(r.onboard_pairs);
    const uint64_t version = r.onboard_version;
    const uint64_t seed = Rng::Derive(o_.seed, 0x6f6e6264ULL, r.id * 65536ull + version).NextU64() >> 11;
    const std::shared_ptr<const nn::Network> current = r.network;
    const std::string name = r.who + "'s memory";
    lock.unlock();
    // The world counts a robot silent for its timeout (1 s) as gone; a held
    // robot sends no actions, so its status must go on while it learns, or a
    // slow GA (a loaded machine) makes the run depend on wall time.
    int64_t last_status = MonotonicNs();
    const ga::ProgressFn alive = [&](const ga::GenerationStats&) {
      const int64_t now = MonotonicNs();
      if (now - last_status < static_cast<int64_t>(o_.status_period_s * 1e9)) return;
      std::lock_guard relock(*lock.mutex());
      PublishStatus(r);
      last_status = now;
    };
    std::shared_ptr<const nn::Network> net;
    std::string failure, summary;
    try {
      const learn::Learner& l = learn::FindLearner(o_.anytime.onboard_learner);
      const learn::Settings st = learn::ParseSettings(l, o_.anytime.onboard_parameters, seed);
      if (l.input == learn::LearnerInput::kSimModel) {
        const learn::SimInput in{learn::FitRobotModel(pairs), o_.sim_base, current.get()};
        learn::SimLearned got = l.grow_in_sim(in, st, pool_, alive);
        summary = in.model.Text();
        net = std::make_shared<const nn::Network>(std::move(got.network));
      } else {
        learn::Learned got = learn::LearnFollower(l, {pairs, nullptr, name}, st.params, st.grow, pool_, alive);
        summary = "score " + std::to_string(got.grown.score);
        net = std::make_shared<const nn::Network>(std::move(got.grown.network));
      }
    } catch (const std::exception& e) {
      failure = e.what();
    }
    lock.lock();
    r.onboard_due = false;
    const uint64_t tick = r.held ? r.held->tick : r.answered_tick;
    const std::string misfit = net ? Misfit(r, net->shape()) : "";
    if (net && misfit.empty()) {
      ++r.learned_onboard;
      Record(r, "sent", version, 0, "learned onboard");  // the robot is its own source
      Install(r, net, version, o_.anytime.onboard_learner + " onboard, " + summary, tick);
    } else {
      r.delib->GaveUp(tick);
      Note(r, "onboard learning gave nothing: " + (failure.empty() ? misfit : failure) + "; keeping v" +
                  std::to_string(r.controller_version));
    }
    ReleaseHeld(r, MonotonicNs());
  }

  void Judge(Robot& r, uint64_t tick, bool kept) {
    r.judged = {.version = r.controller_version,
                .tick = tick,
                .kept = kept,
                .level = r.delib->probation_level(),
                .baseline = r.delib->baseline()};
  }

  void RollBack(Robot& r, uint64_t tick, const std::string& why) {
    ++r.rolled_back;
    const uint64_t rejected = r.controller_version;
    const Robot::Previous prev = r.previous;
    r.previous.valid = false;
    if (prev.network) {
      r.controller = std::make_unique<control::NetworkController>(prev.network, o_.body);
    } else {
      r.controller = o_.initial == "none" ? nullptr
                                           : control::MakeController(control::ParseControllerSpec(o_.initial), o_.body, o_.dt,
                                                                     o_.settings, Rng::Derive(o_.seed, 0x6374726cULL, r.id));
    }
    r.network = prev.network;
    r.controller_kind = prev.kind;
    r.graph->Restart(tick);
    // A new version for the old network: a restarted robot or a late joiner
    // never re-applies the rejected one.
    r.controller_version = ++r.max_version;
    Record(r, "rolled_back", rejected);
    Record(r, "sent", r.controller_version, 0, "rollback to v" + std::to_string(prev.version));
    Record(r, "applied", r.controller_version);
    Note(r, "rolled back v" + std::to_string(rejected) + " at tick " + std::to_string(tick) + " (" + why + "): v" +
                std::to_string(prev.version) + "'s " + prev.kind + " runs again as v" + std::to_string(r.controller_version));
    if (!prev.network) return;  // nothing the farm could re-issue: the initial controller is the robot's own
    Robot::Ask a;
    a.request.robot_id = r.id;
    a.request.request_id = (uint64_t{r.id} << 40) | (boot_ << 20) | ++r.seq;
    a.request.algorithm = "rollback";
    a.request.version = r.controller_version;
    a.request.base_version = rejected;
    a.request.restore_version = prev.version;
    RecordEnd(r, r.restore, "replaced by a newer rollback");
    Record(r, "uploaded", 0, a.request.request_id);
    r.restore = std::move(a);
  }

  void OnLearnStatus(const msg::LearnStatus& st) {
    Robot* r = Find(st.robot_id);
    if (r == nullptr) return;
    for (std::optional<Robot::Ask>* slot : {&r->ask, &r->restore}) {
      std::optional<Robot::Ask>& a = *slot;
      if (!a || a->request.request_id != st.request_id) continue;
      // A refusal (failed without being queued) is an answer, not an
      // acknowledgement: nothing was spooled for it.
      if (!a->acked && st.state != msg::LearnState::kFailed) {
        Record(*r, "acked", 0, st.request_id, {}, st.worker);
        if (!o_.quiet) Log(r->who, "request " + std::to_string(st.request_id) + " acknowledged by " + st.worker);
      }
      a->acked = true;
      a->worker = st.worker;
      if (st.state == msg::LearnState::kRunning)
        r->message = "farm: " + st.worker + " at generation " + std::to_string(st.generation) + ", best " +
                     std::to_string(st.best_fitness);
      if (st.state == msg::LearnState::kFailed && !a->resolved) {
        a->resolved = true;
        if (slot == &r->ask) r->delib->GaveUp(r->answered_tick);
        Note(*r, "the farm failed request " + std::to_string(st.request_id) + ": " + st.message + "; keeping v" +
                     std::to_string(r->controller_version));
      }
      if (st.state == msg::LearnState::kDone && slot == &r->restore) a->resolved = true;
    }
  }

  void SendAsks(Robot& r, int64_t now) {
    for (std::optional<Robot::Ask>* slot : {&r.ask, &r.restore}) {
      std::optional<Robot::Ask>& a = *slot;
      if (!a || a->resolved) continue;
      // Until acknowledged, memory and request every upload_retry_s: a farm
      // that is down loses nothing. After, the request alone now and then:
      // learn status is volatile, and a worker that answered before this
      // robot's reader matched it answers again.
      const double every = a->acked ? 5 * o_.anytime.upload_retry_s : o_.anytime.upload_retry_s;
      if (a->last_sent != 0 && now - a->last_sent < static_cast<int64_t>(every * 1e9)) continue;
      if (!a->acked && !a->memory.pairs.empty()) memory_w_.Write(a->memory);
      request_w_.Write(a->request);
      a->last_sent = now;
    }
  }

  void CheckHold(Robot& r, int64_t now) {
    if (!r.held || !r.ask || r.ask->resolved || r.onboard_due) return;
    const double held_s = static_cast<double>(now - r.held_since) * 1e-9;
    if (!r.ask->acked && held_s > o_.anytime.hold_ack_s) {
      Note(r, "no farm worker acknowledged request " + std::to_string(r.ask->request.request_id) + " in " +
                  std::to_string(o_.anytime.hold_ack_s) + " s");
      if (o_.anytime.onboard_fallback) return StartOnboard(r, r.held->tick);
      r.ask->resolved = true;
      r.delib->GaveUp(r.held->tick);
    } else if (held_s > o_.anytime.hold_max_s) {
      r.ask->resolved = true;
      r.delib->GaveUp(r.held->tick);
      Note(r, "waited " + std::to_string(o_.anytime.hold_max_s) + " s for request " +
                  std::to_string(r.ask->request.request_id) + "; going on with v" + std::to_string(r.controller_version) +
                  " (this run no longer reproduces)");
    }
  }

  void ReleaseHeld(Robot& r, int64_t now) {
    if (!r.held || MustHold(r, r.held->tick)) return;
    const msg::SensorReading s = *r.held;
    r.held.reset();
    try {
      OnReading(s, now);
    } catch (const std::exception& e) {
      Log(r.who, std::string("error answering a held reading: ") + e.what());
    }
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

  void PublishStatus(Robot& r) { status_w_.Write(StatusOf(r)); }

  msg::RobotStatus StatusOf(Robot& r) {
    r.status_due = false;
    msg::RobotStatus s;
    s.robot_id = r.id;
    s.instance = instance_;
    s.tick = r.answered_tick;
    s.controller = r.controller ? r.controller_kind : "none";
    s.controller_version = r.controller_version;
    s.has_assignment = r.assigned;
    s.leader_id = r.leader;
    s.goal_metric = r.delib->goal().level();
    s.observer = ObserverOf(r);
    s.refused_controllers = r.refused_controllers;
    s.refused_readings = r.refused_readings;
    s.memory_size = static_cast<uint32_t>(r.memory.size());
    s.message = r.message;
    s.learn_request_id = r.ask && !r.ask->resolved ? r.ask->request.request_id : r.last_request_id;
    s.previous_version = r.previous.valid ? r.previous.version : 0;
    s.noticed = r.noticed;
    s.kept = r.kept;
    s.rolled_back = r.rolled_back;
    s.learned_onboard = r.learned_onboard;
    s.judged_version = r.judged.version;
    s.judged_kept = r.judged.kept;
    s.judged_level = r.judged.level;
    s.judged_baseline = r.judged.baseline;
    s.judged_tick = r.judged.tick;
    s.goal_trend = r.delib->goal().trend();
    if (const observer::GraphObserver* g = r.graph->observer()) {
      const observer::Observation& ob = g->last();
      s.graph_state = ob.surprised     ? msg::GraphState::kSurprised
                      : ob.cluster < 0 ? msg::GraphState::kUnknown
                                       : msg::GraphState::kLocated;
      s.graph_cluster = ob.cluster;
      s.graph_confidence = ob.confidence;
      s.graph_surprise = ob.surprise_rate;
      s.graph_progress = ob.progress;
      s.graph_clusters = static_cast<uint32_t>(g->experienced());
    } else {
      s.graph_state = msg::GraphState::kNone;
      s.graph_cluster = s.graph_progress = -1;
    }
    s.surprised = r.graph->crossings();
    s.batch_host = batch_host_;
    return s;
  }

  msg::ObserverState ObserverOf(const Robot& r) const {
    if (r.world_lost || !r.controller) return msg::ObserverState::kWaiting;
    switch (r.delib->phase()) {
      case anytime::Phase::kWaiting: return msg::ObserverState::kWaiting;
      case anytime::Phase::kWatching: return msg::ObserverState::kWatching;
      case anytime::Phase::kRecording:
        return o_.anytime.explore ? msg::ObserverState::kExploring : msg::ObserverState::kRecording;
      case anytime::Phase::kAsking: return msg::ObserverState::kAsking;
      case anytime::Phase::kLearningOnboard: return msg::ObserverState::kLearningOnboard;
      case anytime::Phase::kProbation: return msg::ObserverState::kProbation;
    }
    return msg::ObserverState::kWatching;
  }

  const RobotOptions& o_;
  std::string instance_;
  bool claimed_ = false;
  fleet::HistoryLog history_;
  std::shared_ptr<transport::Signal> signal_;
  transport::RobotFilter mine_;  // this process reads only its robots' samples
  const uint32_t batch_host_;  // > 0: readings and actions as this host's batches (RobotOptions::batch)
  transport::Writer<msg::ActionCommand> action_w_;
  transport::Writer<msg::ActionBatch> action_batch_w_;
  msg::ActionBatch answers_;  // the batch being answered (under mu_)
  bool collecting_ = false;
  std::vector<msg::RobotStatus> statuses_;  // due this round of the main loop
  transport::Writer<msg::RobotStatus> status_w_;
  transport::Writer<msg::RecentMemory> memory_w_;
  transport::Writer<msg::LearnRequest> request_w_;
  uint64_t boot_;
  ThreadPool pool_{1};  // onboard learning: one thread, beside the control path
  std::atomic<bool> lockstep_{false};
  std::mutex mu_;                // robots_ and the readers' draining
  std::atomic<bool> acting_{false};
  transport::Reader<msg::SensorReading> sensor_r_;
  transport::Reader<msg::SensorBatch> sensor_batch_r_;
  transport::Reader<msg::RobotStatus> status_r_;
  transport::Reader<msg::Controller> controller_r_;
  transport::Reader<msg::FormationAssignment> formation_r_;
  transport::Reader<msg::WorldClock> clock_r_;
  transport::Reader<msg::LearnStatus> learn_r_;
  std::vector<std::unique_ptr<Robot>> robots_;
  std::unordered_map<uint32_t, size_t> index_;
  std::vector<sim::SensorReading> siblings_;
  bool world_finished_ = false;
};

}  // namespace

}  // namespace shoal::robot

namespace shoal::service {

using namespace shoal::robot;

namespace {

// The claim protocol of common/fleet/claim.h on shoal/robot_claim, with
// running robots heard on shoal/robot_status. Entries not heard for
// `expiry` are dropped: a claimant or robot that died frees its id.
class Claimant {
 public:
  Claimant(const RobotOptions& o, transport::Participant& dds, std::string instance)
      : o_(o),
        range_(*o.claim),
        me_(std::move(instance)),
        signal_(std::make_shared<transport::Signal>()),
        claim_w_(dds.CreateWriter(transport::topics::kRobotClaim)),
        claim_r_(dds.CreateReader(transport::topics::kRobotClaim, signal_)),
        status_r_(dds.CreateReader(transport::topics::kRobotStatus, signal_)),
        expiry_ns_(static_cast<int64_t>(std::max(2.0, 8 * o.status_period_s) * 1e9)) {}

  // After Claim: go on announcing the id until this robot's own status has
  // been heard for a second, so that a late status never leaves the id
  // looking free (claims expire when unheard). Runs on its own thread.
  void HoldUntilStatusHeard(uint32_t id, const std::stop_token& stop) {
    int64_t heard_at = 0;
    while (!stop.stop_requested()) {
      Announce(id);
      std::this_thread::sleep_for(std::chrono::milliseconds(250));
      status_r_.ForEach([&](const msg::RobotStatus& s) {
        if (s.instance == me_ && s.robot_id == id && heard_at == 0) heard_at = MonotonicNs();
      });
      claim_r_.ForEach([](const msg::RobotClaim&) {});
      if (heard_at != 0 && MonotonicNs() - heard_at > 1'000'000'000) return;
    }
  }

  // The id taken, or nothing when stopped first.
  std::optional<uint32_t> Claim(const std::stop_token& stop) {
    const std::string range = std::to_string(range_.first) + "-" + std::to_string(range_.last);
    // Past one of Fast DDS's 3 s discovery announcements: a robot missed in
    // the first burst (containers starting on a loaded host) is heard by
    // then, so the first choice is rarely wrong; the check below catches it
    // when it is.
    Listen(stop, std::max(o_.claim_wait_s, 3.5), 0);
    bool said_standby = false;
    while (!stop.stop_requested()) {
      const std::optional<uint32_t> id = fleet::ChooseId(range_, me_, View());
      if (!id) {
        if (!said_standby && !o_.quiet)
          Log("claimant " + me_, "every robot id in " + range + " is taken; standing by as a spare until one is free");
        said_standby = true;
        Listen(stop, 0.5, 0);
        continue;
      }
      // Long enough for a claim made at the same moment to arrive: reliable
      // and transient local, it comes within a discovery round.
      if (Listen(stop, 1.5, *id)) {
        if (!o_.quiet)
          Log("robot " + std::to_string(*id), "claimed this id from " + range + (said_standby ? " after standing by" : "") +
                                                  " (" + me_ + ")");
        return id;
      }
      if (!o_.quiet) Log("claimant " + me_, "robot " + std::to_string(*id) + " was claimed by another at the same time; choosing again");
      Listen(stop, 0.25, 0);
    }
    return std::nullopt;
  }

 private:
  // Announce `id` (0: choosing) and listen for `seconds`, longer once a new
  // peer matched. For a decided id: false as soon as it must be given up.
  bool Listen(const std::stop_token& stop, double seconds, uint32_t id) {
    int64_t end = MonotonicNs() + static_cast<int64_t>(seconds * 1e9);
    int64_t last_announce = 0;
    while (MonotonicNs() < end && !stop.stop_requested()) {
      const int64_t now = MonotonicNs();
      if (now - last_announce > 250'000'000) {
        Announce(id);
        last_announce = now;
      }
      signal_->WaitFor(std::chrono::milliseconds(20));
      if (const int m = claim_r_.matched() + status_r_.matched(); m > matched_) {
        matched_ = m;
        end = std::max(end, MonotonicNs() + 1'000'000'000);
      }
      Drain();
      if (id != 0 && fleet::MustYield(id, me_, View())) return false;
    }
    return true;
  }

  void Announce(uint32_t id) {
    msg::RobotClaim c;
    c.claimant = fleet::ClaimantKey(me_);
    c.instance = me_;
    c.first_id = range_.first;
    c.last_id = range_.last;
    c.claimed_id = id;
    claim_w_.Write(c);
  }

  void Drain() {
    const int64_t now = MonotonicNs();
    claim_r_.ForEach([&](const msg::RobotClaim& c) {
      if (c.instance == me_) return;
      // A choosing claimant of another range does not share my ids out.
      if (c.claimed_id == 0 && (c.first_id != range_.first || c.last_id != range_.last)) return;
      claims_[c.instance] = {c.claimed_id, now};
    });
    status_r_.ForEach([&](const msg::RobotStatus& s) {
      if (s.instance == me_) return;
      if (s.message == "shut down") {
        running_.erase(s.robot_id);
        return;
      }
      running_[s.robot_id] = {s.instance, now};
      // A batched host reports each robot seldom (status_rate_cap): any of
      // its statuses says the robots already heard of it still run.
      if (s.batch_host > 0)
        for (auto& [id, r] : running_)
          if (r.instance == s.instance) r.heard = now;
    });
  }

  fleet::ClaimView View() {
    const int64_t now = MonotonicNs();
    fleet::ClaimView v;
    // What was not heard within the expiry is forgotten: its owner died.
    const auto fresh = [&](auto& heard, auto& into, auto value) {
      std::erase_if(heard, [&](const auto& e) { return now - e.second.heard > expiry_ns_; });
      for (const auto& [key, e] : heard) into[key] = value(e);
    };
    fresh(claims_, v.claims, [](const HeardClaim& e) { return e.id; });
    fresh(running_, v.running, [](const HeardRobot& e) { return e.instance; });
    return v;
  }

  struct HeardClaim {
    uint32_t id;
    int64_t heard;
  };
  struct HeardRobot {
    std::string instance;
    int64_t heard;
  };
  const RobotOptions& o_;
  fleet::ClaimRange range_;
  std::string me_;
  std::shared_ptr<transport::Signal> signal_;
  transport::Writer<msg::RobotClaim> claim_w_;
  transport::Reader<msg::RobotClaim> claim_r_;
  transport::Reader<msg::RobotStatus> status_r_;
  int64_t expiry_ns_;
  int matched_ = 0;
  std::map<std::string, HeardClaim> claims_;
  std::map<uint32_t, HeardRobot> running_;
};

}  // namespace

template <>
int Service<robot::RobotOptions>::Run(std::stop_token stop) {
  if (!options_.claim) {
    RobotHost host(options_, dds_, std::move(stop));
    return host.Run();
  }
  RobotOptions::HeldClaim none;
  RobotOptions::HeldClaim& held = options_.held ? *options_.held : none;
  const std::string instance = held.id != 0 ? held.instance : InstanceId();
  Claimant claimant(options_, dds_, instance);
  // Joining again on a new participant (a secure pair never matched): the id
  // is still this process's, announced anew until its status is heard.
  const std::optional<uint32_t> id = held.id != 0 ? std::optional<uint32_t>(held.id) : claimant.Claim(stop);
  if (!id) return 0;
  held = {*id, instance};
  // The claim goes on being announced until the robot's own status is out.
  std::jthread hold([&](std::stop_token t) { claimant.HoldUntilStatusHeard(*id, t); });
  RobotOptions o = options_;
  o.ids = {*id};
  RobotHost host(o, dds_, stop, instance, true);
  return host.Run();
}

}  // namespace shoal::service
