// shoal farm status|ask|push: a learning farm seen and driven from a
// terminal, as one more DDS participant (services/README.md, "The learning
// farm"). `ask` does what a robot's deliberator does (upload a memory, ask,
// wait for the answer); `push` is a controller pushed by hand.
#include <chrono>
#include <iostream>
#include <map>
#include <thread>

#include "common/fleet/history.h"
#include "common/memory/memory_file.h"
#include "common/nn/network_file.h"
#include "services/common/main_util.h"
#include "services/common/service.h"
#include "tools/shoal/commands.h"
#include "tools/shoal/report.h"

namespace shoal::cli {
namespace {

using Clock = std::chrono::steady_clock;

const char* StateName(msg::LearnState s) {
  switch (s) {
    case msg::LearnState::kQueued: return "queued";
    case msg::LearnState::kRunning: return "running";
    case msg::LearnState::kDone: return "done";
    case msg::LearnState::kFailed: return "failed";
  }
  return "?";
}

struct StatusOpts {
  service::DdsOptions dds;
  // Past the DDS discovery's 3 s announcement period: a worker whose first
  // announcements were missed (a loaded machine) is heard by then.
  double seconds = 4;
};

int Status(const StatusOpts& o) {
  auto dds = service::MakeParticipant(o.dds, "shoal-farm-status", "observer");
  auto beats = dds->CreateReader(transport::topics::kFarmWorker);
  auto statuses = dds->CreateReader(transport::topics::kLearnStatus);
  auto robots = dds->CreateReader(transport::topics::kRobotStatus);
  std::map<uint32_t, msg::FarmWorker> workers;
  std::map<uint64_t, msg::LearnStatus> jobs;
  std::map<uint32_t, msg::RobotStatus> judged;
  const auto end = Clock::now() + std::chrono::duration<double>(o.seconds);
  while (Clock::now() < end) {
    beats.ForEach([&](const msg::FarmWorker& b) { workers[b.worker_id] = b; });
    statuses.ForEach([&](const msg::LearnStatus& s) { jobs[s.request_id] = s; });
    robots.ForEach([&](const msg::RobotStatus& r) {
      if (r.judged_version) judged[r.robot_id] = r;
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::vector<std::vector<std::string>> w = {{"worker", "instance", "spooled", "owned", "running", "generation", "done", "failed"}};
  for (const auto& [id, b] : workers)
    w.push_back({std::to_string(id) + (b.stopping ? " (stopping)" : b.ready ? "" : " (starting)"), b.instance, std::to_string(b.spooled),
                 std::to_string(b.owned), b.running_request ? std::to_string(b.running_request) : "-",
                 std::to_string(b.generation), std::to_string(b.done), std::to_string(b.failed)});
  std::cout << workers.size() << " worker(s) heard in " << o.seconds << " s\n";
  PrintTable(w);
  std::vector<std::vector<std::string>> j = {{"request", "robot", "state", "generation", "best", "version", "worker", "message"}};
  for (const auto& [id, s] : jobs)
    j.push_back({std::to_string(id), std::to_string(s.robot_id), StateName(s.state), std::to_string(s.generation),
                 std::to_string(s.best_fitness), s.controller_version ? "v" + std::to_string(s.controller_version) : "-",
                 s.worker, s.message});
  std::cout << "\n" << jobs.size() << " request(s) heard of\n";
  PrintTable(j);
  std::vector<std::vector<std::string>> r = {{"robot", "runs", "last judged", "on probation", "level", "before", "at tick"}};
  for (const auto& [id, st] : judged)
    r.push_back({std::to_string(id), "v" + std::to_string(st.controller_version), "v" + std::to_string(st.judged_version),
                 st.judged_kept ? "kept" : "rolled back", std::to_string(st.judged_level),
                 std::to_string(st.judged_baseline), std::to_string(st.judged_tick)});
  std::cout << "\n" << judged.size() << " robot(s) reported a probation (their own goal metric)\n";
  PrintTable(r);
  return 0;
}

struct AskOpts {
  service::DdsOptions dds;
  uint32_t robot = 1;
  std::string memory, learner = "ga-sim", parameters;
  uint64_t request_id = 0, version = 2, base_version = 0, seed = 1;
  double wait_s = 60, retry_s = 1;
  bool no_memory = false;
};

msg::LearnRequest MakeRequest(const AskOpts& o) {
  msg::LearnRequest q;
  q.robot_id = o.robot;
  q.request_id = o.request_id ? o.request_id
                              : (uint64_t{o.robot} << 40) | static_cast<uint64_t>(service::NowNs() / 1000 & 0xffffffffffULL);
  q.memory_id = q.request_id;
  q.algorithm = o.learner;
  q.parameters = o.parameters;
  q.seed = o.seed;
  q.version = o.version;
  q.base_version = o.base_version;
  return q;
}

// What the farm says of one request, as it says it.
struct Watch {
  const msg::LearnRequest& q;
  bool acked = false;
  int controllers = 0, result = -1;  // -1: no answer yet
  msg::LearnState last = msg::LearnState::kQueued;
  std::string last_worker{};

  void Status(const msg::LearnStatus& s) {
    if (s.request_id != q.request_id) return;
    acked = true;
    if (s.state != last || s.worker != last_worker || s.state == msg::LearnState::kFailed)
      std::cout << "  " << StateName(s.state) << " (" << s.worker << ")" << (s.message.empty() ? "" : ": " + s.message) << "\n";
    last = s.state;
    last_worker = s.worker;
    if (s.state == msg::LearnState::kDone) result = 0;
    if (s.state == msg::LearnState::kFailed) result = service::kExitFailure;
  }
  void Pushed(const msg::Controller& c) {
    if (c.request_id != q.request_id) return;
    ++controllers;
    std::cout << "  controller v" << c.version << " (" << c.learner << ") pushed for it\n";
  }
};

// Uploads, asks, re-sends until acknowledged, and waits for the end: what a
// robot does. Prints every state change and each controller pushed for the
// request; exit 0 when done, 2 when failed or out of time.
int Ask(const AskOpts& o) {
  std::cout << std::unitbuf;  // each state change as it happens, also into a file that a script watches
  const msg::LearnRequest q = MakeRequest(o);
  msg::RecentMemory mem;
  if (!o.no_memory) {
    memory::MemoryFile m = memory::LoadMemory(o.memory);
    m.header.robot = o.robot;
    mem = service::ToWire(m, q.memory_id, o.base_version);
  }
  auto dds = service::MakeParticipant(o.dds, "shoal-farm-ask", "robot-" + std::to_string(o.robot));
  auto memory_w = dds->CreateWriter(transport::topics::kMemory);
  auto request_w = dds->CreateWriter(transport::topics::kLearnRequest);
  auto status_r = dds->CreateReader(transport::topics::kLearnStatus);
  auto controller_r = dds->CreateReader(transport::topics::kController);
  std::cout << "request " << q.request_id << ": " << q.algorithm << " for robot " << q.robot_id << " -> v" << q.version
            << " (" << mem.pairs.size() << " pairs)\n";
  Watch w{q};
  const Clock::time_point end =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.wait_s));
  auto last_sent = Clock::time_point{};
  // A pushed controller may follow LEARN_DONE on its own topic: listen a moment longer.
  auto linger = Clock::time_point::max();
  while (Clock::now() < std::min(end, linger) && w.result != service::kExitFailure) {
    // As a robot does: memory and request until acknowledged, then the
    // request alone now and then (a final status sent before this reader
    // matched its worker is sent again in answer).
    const double every = w.acked ? 5 * o.retry_s : o.retry_s;
    if (Clock::now() - last_sent > std::chrono::duration<double>(every)) {
      if (!w.acked && !o.no_memory) memory_w.Write(mem);
      request_w.Write(q);
      last_sent = Clock::now();
    }
    status_r.ForEach([&](const msg::LearnStatus& s) { w.Status(s); });
    controller_r.ForEach([&](const msg::Controller& c) { w.Pushed(c); });
    if (w.result == 0 && w.controllers > 0 && linger == Clock::time_point::max())
      linger = Clock::now() + std::chrono::milliseconds(500);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::cout << "controllers pushed for request " << q.request_id << ": " << w.controllers << "\n";
  if (w.result < 0) {
    std::cerr << "shoal: request " << q.request_id << ": no answer in " << o.wait_s << " s"
              << (w.acked ? "" : " (no worker acknowledged it)") << "\n";
    return service::kExitFailure;
  }
  return w.result;
}

struct PushOpts {
  service::DdsOptions dds;
  uint32_t robot = 1;
  std::string network;
  uint64_t version = 100;
  double linger_s = 3;
  double match_s = 10;
  std::string event_log;
};

// Transient local: the sample stays with this writer while it lives, so
// the command waits for a robot to match and then lingers.
int Push(const PushOpts& o) {
  const nn::NetworkRecord rec = nn::LoadNetwork(o.network);
  nn::Provenance prov = rec.provenance;
  if (prov.learner.empty()) prov.learner = "pushed by hand";
  msg::Controller c = service::ToWire(rec.network, prov, o.robot, o.version);
  auto dds = service::MakeParticipant(o.dds, "shoal-farm-push", "console");
  auto w = dds->CreateWriter(transport::topics::kController);
  const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.match_s));
  while (w.matched() == 0 && Clock::now() < end) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  w.Write(c);
  fleet::HistoryLog(o.event_log, "shoal farm push", service::InstanceId())
      .Record({.event = "sent", .detail = "pushed by hand", .robot = o.robot, .version = o.version});
  std::cout << "pushed " << o.network << " to robot " << o.robot << " as v" << o.version << " (" << w.matched()
            << " reader(s) matched)\n";
  std::this_thread::sleep_for(std::chrono::duration<double>(o.linger_s));
  return 0;
}

}  // namespace

void AddFarm(CLI::App& app, RunFn* run) {
  auto* farm = app.add_subcommand("farm", "The learning farm: its workers and jobs, asking it, pushing by hand");
  farm->require_subcommand(1);
  auto* st = farm->add_subcommand("status", "Listen to the farm for a while: its workers, the requests and their states");
  auto so = std::make_shared<StatusOpts>();
  st->add_option("--seconds", so->seconds, "Listen this long")->capture_default_str()->check(CLI::Range(0.1, 600.0));
  service::AddDdsOptions(*st, &so->dds);
  st->callback([so, run] { *run = [so] { return Status(*so); }; });

  auto* ask = farm->add_subcommand("ask", "Upload a memory and ask for a controller, as a robot does; wait for the answer");
  auto ao = std::make_shared<AskOpts>();
  ask->add_option("--robot", ao->robot, "Robot id the request is for")->capture_default_str()->check(CLI::Range(1u, 1u << 30));
  ask->add_option("--memory", ao->memory, "Memory file to upload (shoal explore, shoal-robot --save-memory)");
  ask->add_flag("--no-memory", ao->no_memory, "Ask without uploading a memory (the farm should refuse)");
  ask->add_option("--learner", ao->learner, "Learner (shoal learn --list), or ga-sim")->capture_default_str();
  ask->add_option("--parameters", ao->parameters, "The learner's settings, \"key=value ...\"");
  ask->add_option("--request-id", ao->request_id, "Request id (default: from the robot id and the clock)");
  ask->add_option("--version", ao->version, "Version the result gets")->capture_default_str();
  ask->add_option("--base-version", ao->base_version, "The robot's current version (ga-sim starts from it)");
  ask->add_option("--seed", ao->seed, "The learner's GA seed")->capture_default_str();
  ask->add_option("--wait", ao->wait_s, "Give up after this many s")->capture_default_str()->check(CLI::Range(0.1, 86400.0));
  service::AddDdsOptions(*ask, &ao->dds);
  ask->callback([ao, run] {
    *run = [ao] {
      if (ao->memory.empty() != ao->no_memory) throw std::invalid_argument("give --memory FILE or --no-memory");
      return Ask(*ao);
    };
  });

  auto* push = farm->add_subcommand("push", "Push a network to a robot by hand (it runs on probation when the robot learns)");
  auto po = std::make_shared<PushOpts>();
  push->add_option("--robot", po->robot, "Robot id")->required()->check(CLI::Range(1u, 1u << 30));
  push->add_option("--network", po->network, "Network file (.pb, .txtpb or the dissertation's text format)")->required();
  push->add_option("--version", po->version, "Version (must be newer than the robot's)")->capture_default_str();
  push->add_option("--linger", po->linger_s, "Keep the sample this long for robots that match late")->capture_default_str();
  push->add_option("--match-wait", po->match_s, "Wait this long for a reader to match before writing")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 600.0));
  service::AddEventLogOption(*push, &po->event_log);
  service::AddDdsOptions(*push, &po->dds);
  push->callback([po, run] { *run = [po] { return Push(*po); }; });
}

}  // namespace shoal::cli
