#include "services/common/service.h"

#include "common/base/utc.h"
#include "common/security/keystore.h"

#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <stdexcept>

namespace shoal::service {

void AddDdsOptions(CLI::App& app, DdsOptions* o) {
  app.add_option("--dds", o->dds, "DDS implementation: fastdds or cyclonedds (default: $SHOAL_DDS, else the build's)");
  app.add_option("--domain", o->domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--fastdds-transport", o->fast_transport, "Fast DDS transports: udp (default), shm (shared memory, UDP discovery), builtin (Fast DDS's own default or the profile file)");
  app.add_option("--rt-priority", o->rt_priority,
                 "Run under SCHED_FIFO at this priority (1-99; needs root or CAP_SYS_NICE), the middleware's threads too")
      ->check(CLI::Range(0, 99));
  app.add_option("--discovery-server", o->discovery_server,
                 "Find peers through this Fast DDS discovery server, HOST[:PORT] (port 11811 by default), instead of "
                 "multicast; the name is looked up again every second, so a server back on a new address is followed")
      ->envname("SHOAL_DISCOVERY_SERVER");
  app.add_option("--security", o->security,
                 "DDS-Security keystore (tools/make-certs): authenticate, and publish and read only what this "
                 "process's enclave permits")
      ->envname("SHOAL_SECURITY");
  app.add_option("--enclave", o->enclave,
                 "The identity to use from the --security keystore (default: the process's role, e.g. world, "
                 "robot-3, farm-1)")
      ->envname("SHOAL_ENCLAVE");
}

void TakeScenarioDds(bool domain_given, int domain, const std::string& security, const std::string& where,
                     DdsOptions* o) {
  if (!domain_given) o->domain = domain;
  if (o->security.empty() && !security.empty()) o->security = security::CheckKeystoreFolder(security, where);
}

std::unique_ptr<transport::Participant> MakeParticipant(const DdsOptions& o, const std::string& name,
                                                        const std::string& default_enclave) {
  if (o.rt_priority > 0) {
    // Before the participant exists, so that every thread it starts inherits the policy.
    sched_param sp{};
    sp.sched_priority = o.rt_priority;
    if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0)
      throw std::runtime_error("--rt-priority " + std::to_string(o.rt_priority) + ": " + std::strerror(errno) +
                               " (SCHED_FIFO needs root or CAP_SYS_NICE)");
  }
  transport::ParticipantOptions p;
  p.backend = o.dds.empty() ? transport::DefaultBackend() : transport::ParseBackend(o.dds);
  p.domain = o.domain;
  p.name = name;
  p.fast_transport = transport::ParseFastTransport(o.fast_transport);
  if (!o.discovery_server.empty()) p.discovery_server = transport::ParseDiscoveryServer(o.discovery_server);
  // The participant's name without the program's prefix, so that the
  // transport's lines sit beside the service's own ("[world] ...").
  const std::string who = name.rfind("shoal-", 0) == 0 ? name.substr(6) : name;
  if (!o.enclave.empty() && o.security.empty())
    throw std::invalid_argument("--enclave " + o.enclave + ": needs --security KEYSTORE");
  if (!o.security.empty())
    p.security = security::LoadEnclave(o.security,
                                       !o.enclave.empty() ? o.enclave : !default_enclave.empty() ? default_enclave : who,
                                       std::time(nullptr));
  p.notice = [who](const std::string& line) { Log(who, line); };
  return transport::Participant::Create(p);
}

namespace {
// SIGUSR2 only wakes the waiter when its owner goes away.
sigset_t StopSignals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGUSR2);
  return set;
}
}  // namespace

StopOnSignal::StopOnSignal() {
  const sigset_t set = StopSignals();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  waiter_ = std::thread([this, set] {
    while (true) {
      int sig = 0;
      if (sigwait(&set, &sig) != 0) continue;
      if (closing_.load()) return;
      if (sig != SIGUSR2) source_.request_stop();
    }
  });
}

StopOnSignal::~StopOnSignal() {
  closing_.store(true);
  pthread_kill(waiter_.native_handle(), SIGUSR2);
  waiter_.join();
}

int64_t NowNs() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

int64_t MonotonicNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

std::string InstanceId() {
  char host[256] = "host";
  gethostname(host, sizeof host - 1);
  const int64_t start = NowNs();  // per call: two hosts in one process differ too
  return std::string(host) + ":" + std::to_string(getpid()) + ":" + std::to_string(start);
}

void Log(const std::string& who, const std::string& message) {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  tm t{};
  localtime_r(&ts.tv_sec, &t);
  std::fprintf(stderr, "%02d:%02d:%02d.%03ld [%s] %s\n", t.tm_hour, t.tm_min, t.tm_sec, ts.tv_nsec / 1'000'000,
               who.c_str(), message.c_str());
}

std::vector<uint32_t> ParseIds(const std::string& text) {
  auto bad = [&](const std::string& why) {
    return std::invalid_argument("ids = '" + text + "': " + why);
  };
  std::vector<uint32_t> ids;
  size_t pos = 0;
  auto number = [&](size_t& p) -> uint32_t {
    size_t end = p;
    while (end < text.size() && std::isdigit(static_cast<unsigned char>(text[end]))) ++end;
    if (end == p || end - p > 9) throw bad("expected ids like 3, 1-99 or 1-4,7");
    const auto v = static_cast<uint32_t>(std::stoul(text.substr(p, end - p)));
    p = end;
    return v;
  };
  while (pos < text.size()) {
    const uint32_t lo = number(pos);
    uint32_t hi = lo;
    if (pos < text.size() && text[pos] == '-') {
      ++pos;
      hi = number(pos);
      if (hi < lo) throw bad("range " + std::to_string(lo) + "-" + std::to_string(hi) + " is reversed");
    }
    if (hi - lo >= 100000 || ids.size() + (hi - lo) >= 100000)
      throw bad("more than 100000 robots in one process");
    for (uint32_t i = lo; i <= hi; ++i) ids.push_back(i);
    if (pos < text.size()) {
      if (text[pos] != ',') throw bad("expected ids like 3, 1-99 or 1-4,7");
      ++pos;
      if (pos == text.size()) throw bad("trailing comma");
    }
  }
  if (ids.empty()) throw bad("expected at least one id");
  std::vector<uint32_t> sorted = ids;
  std::sort(sorted.begin(), sorted.end());
  if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) throw bad("an id is listed twice");
  return ids;
}

msg::Controller ToWire(const nn::Network& net, const nn::Provenance& prov, uint32_t robot_id, uint64_t version) {
  const nn::NetworkShape& s = net.shape();
  msg::Controller c;
  c.robot_id = robot_id;
  c.version = version;
  c.inputs = static_cast<uint32_t>(s.inputs);
  c.hidden = static_cast<uint32_t>(s.hidden);
  c.outputs = static_cast<uint32_t>(s.outputs);
  c.history = static_cast<uint32_t>(s.history);
  c.output_kind = s.output_kind == nn::OutputKind::kWinnerTakeAll ? 1 : 0;
  c.input_transform = static_cast<uint8_t>(s.input_transform);
  c.input_min = s.input_min;
  c.input_max = s.input_max;
  c.output_min = s.output_min;
  c.output_max = s.output_max;
  c.weights = net.weights();
  for (auto t : net.transfer()) c.transfer.push_back(static_cast<uint8_t>(t));
  c.learner = prov.learner;
  c.parameters = prov.parameters;
  c.seed = prov.seed;
  c.fitness = prov.fitness;
  c.fitness_kind = prov.fitness_kind;
  return c;
}

nn::Network FromWire(const msg::Controller& c) {
  if (c.output_kind > 1)
    throw std::invalid_argument("output_kind = " + std::to_string(c.output_kind) + ": expected 0 or 1");
  nn::NetworkShape s;
  s.inputs = static_cast<int>(c.inputs);
  s.hidden = static_cast<int>(c.hidden);
  s.outputs = static_cast<int>(c.outputs);
  s.history = static_cast<int>(c.history);
  s.output_kind = c.output_kind == 1 ? nn::OutputKind::kWinnerTakeAll : nn::OutputKind::kContinuous;
  if (c.input_transform > 1)
    throw std::invalid_argument("input_transform = " + std::to_string(c.input_transform) + ": expected 0 or 1");
  s.input_transform = static_cast<nn::InputTransform>(c.input_transform);
  s.input_min = c.input_min;
  s.input_max = c.input_max;
  s.output_min = c.output_min;
  s.output_max = c.output_max;
  s.Validate();
  std::vector<nn::TransferFunction> transfer;
  for (uint8_t t : c.transfer) {
    if (t > 2) throw std::invalid_argument("transfer = " + std::to_string(t) + ": expected 0, 1 or 2");
    transfer.push_back(static_cast<nn::TransferFunction>(t));
  }
  return nn::Network(s, c.weights, std::move(transfer));
}

msg::RecentMemory ToWire(const memory::MemoryFile& m, uint64_t memory_id, uint64_t controller_version) {
  msg::RecentMemory w;
  w.robot_id = m.header.robot;
  w.memory_id = memory_id;
  w.controller_version = controller_version;
  w.pairs.reserve(m.pairs.size());
  for (const memory::SensorActionPair& p : m.pairs)
    w.pairs.push_back({p.left, p.intensity, p.right, p.action, p.turn, p.speed, p.tick});
  return w;
}

// The wire carries ticks, not times: a memory's clock is its ticks at 50 Hz
// (the world's dt), which is what every recorder here uses.
memory::MemoryFile FromWire(const msg::RecentMemory& m) {
  memory::MemoryFile f;
  f.header.robot = m.robot_id;
  f.header.controller = "v" + std::to_string(m.controller_version);
  f.header.recorder = "shoal-robot via shoal/memory";
  f.header.created_utc = NowUtc();
  f.pairs.reserve(m.pairs.size());
  for (const msg::SensorActionPair& p : m.pairs)
    f.pairs.push_back({.left = p.left, .intensity = p.intensity, .right = p.right, .action = p.action, .turn = p.turn,
                       .speed = p.speed, .tick = p.tick, .time = static_cast<double>(p.tick) * f.header.dt});
  return f;
}

}  // namespace shoal::service
