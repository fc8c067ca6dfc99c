// shoal bench dds: the distributed system's figures, side by side in one run.
//  (a/b) sensor -> action -> world latency in real time at 50 Hz with N robot
//        processes, on Fast DDS shared memory, Fast DDS UDP and Cyclone DDS,
//        beside the machine's floor (a bare 20 ms sleep loop, a raw UDP
//        loopback ping-pong), on the idle machine and again during each run,
//        and each run's latency as a ratio to them;
//  (c)   lockstep ticks per second with 1, 5 and 20 robot processes;
//  (d)   CPU and peak memory per robot process (from wait4);
//  (e)   many robots hosted in few processes, a sample per robot against one
//        batch per host per tick, in lockstep and in real time.
// Prints tables; never fails on timing.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <thread>

#include "common/record/recording.h"
#include "services/record/topic_list.h"
#include "tools/shoal/bench_dds.h"
#include "tools/shoal/launch.h"
#include "tools/shoal/report.h"

namespace shoal::cli {
namespace {

struct Lat {
  double p50 = 0, p99 = 0, max = 0;
};

Lat Percentiles(std::vector<double> v) {
  Lat l;
  if (v.empty()) return l;
  std::sort(v.begin(), v.end());
  auto at = [&](double q) { return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size() - 1) + 0.5))]; };
  l.p50 = at(0.5);
  l.p99 = at(0.99);
  l.max = v.back();
  return l;
}

// Round trips of a 64-byte datagram to an echoing child process over loopback.
Lat UdpPingPong(int trips) {
  const int srv = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  bind(srv, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
  socklen_t len = sizeof addr;
  getsockname(srv, reinterpret_cast<sockaddr*>(&addr), &len);
  const pid_t child = fork();
  if (child == 0) {
    char buf[64];
    sockaddr_in from{};
    for (int i = 0; i < trips; ++i) {
      socklen_t fl = sizeof from;
      const ssize_t n = recvfrom(srv, buf, sizeof buf, 0, reinterpret_cast<sockaddr*>(&from), &fl);
      if (n > 0) sendto(srv, buf, static_cast<size_t>(n), 0, reinterpret_cast<sockaddr*>(&from), fl);
    }
    _exit(0);
  }
  const int cli = socket(AF_INET, SOCK_DGRAM, 0);
  char buf[64] = {};
  std::vector<double> us;
  for (int i = 0; i < trips; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    sendto(cli, buf, sizeof buf, 0, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
    if (recv(cli, buf, sizeof buf, 0) <= 0) break;
    us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
  }
  waitpid(child, nullptr, 0);
  close(cli);
  close(srv);
  return Percentiles(us);
}

// How late a bare loop wakes for 20 ms deadlines on this machine: the floor
// under any real-time tick, whatever the middleware.
std::pair<Lat, int> TimerFloor(int ticks) {
  using namespace std::chrono;
  std::vector<double> late;
  const auto t0 = steady_clock::now();
  for (int k = 1; k <= ticks; ++k) {
    const auto deadline = t0 + milliseconds(20 * k);
    std::this_thread::sleep_until(deadline);
    late.push_back(duration<double, std::micro>(steady_clock::now() - deadline).count());
  }
  const int missed = static_cast<int>(std::count_if(late.begin(), late.end(), [](double us) { return us > 20000; }));
  return {Percentiles(late), missed};
}

// The machine's floor measured beside a run, in this (otherwise idle)
// process: a thread sleeping to 20 ms deadlines, as a world's real-time tick
// does, and a 64-byte UDP round trip over loopback to an echo thread, one
// every 20 ms, each ping numbered so that a late reply is never taken for a
// later ping's. What they show while the services run is the part of a DDS
// row's latency the machine itself adds under that load. The sockets are
// close-on-exec: the services launched meanwhile inherit nothing.
class FloorProbe {
 public:
  struct Result {
    Lat sleep, udp;
    int sleep_ticks = 0, sleep_missed = 0, trips = 0, lost = 0;
    bool ok = false;
  };

  FloorProbe() {
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    echo_ = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    ping_ = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    socklen_t len = sizeof addr;
    // The echo and the pinger look up every 0.1 s to see whether to stop.
    const timeval tv{0, 100'000};
    ok_ = echo_ >= 0 && ping_ >= 0 && bind(echo_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0 &&
          getsockname(echo_, reinterpret_cast<sockaddr*>(&addr), &len) == 0 &&
          setsockopt(echo_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv) == 0 &&
          setsockopt(ping_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv) == 0;
    echo_addr_ = addr;
    if (!ok_) {
      std::cerr << "bench dds: no UDP floor beside the runs (a loopback socket failed)\n";
      return;
    }
    threads_.emplace_back([this] { Echo(); });
    threads_.emplace_back([this] { Sleeper(); });
    threads_.emplace_back([this] { Pinger(); });
  }
  ~FloorProbe() { Stop(); }
  FloorProbe(const FloorProbe&) = delete;
  FloorProbe& operator=(const FloorProbe&) = delete;

  Result Stop() {
    stop_ = true;
    for (auto& t : threads_)
      if (t.joinable()) t.join();
    if (echo_ >= 0) close(echo_), echo_ = -1;
    if (ping_ >= 0) close(ping_), ping_ = -1;
    Result r;
    r.ok = ok_;
    r.sleep = Percentiles(late_);
    r.sleep_ticks = static_cast<int>(late_.size());
    r.sleep_missed = static_cast<int>(std::count_if(late_.begin(), late_.end(), [](double us) { return us > 20000; }));
    r.udp = Percentiles(trips_);
    r.trips = static_cast<int>(trips_.size());
    r.lost = lost_;
    return r;
  }

 private:
  void Echo() {
    char buf[64];
    while (!stop_) {
      sockaddr_in from{};
      socklen_t fl = sizeof from;
      const ssize_t n = recvfrom(echo_, buf, sizeof buf, 0, reinterpret_cast<sockaddr*>(&from), &fl);
      if (n > 0) sendto(echo_, buf, static_cast<size_t>(n), 0, reinterpret_cast<sockaddr*>(&from), fl);
    }
  }
  void Sleeper() {
    using namespace std::chrono;
    const auto t0 = steady_clock::now();
    for (int k = 1; !stop_; ++k) {
      const auto deadline = t0 + milliseconds(20 * k);
      std::this_thread::sleep_until(deadline);
      late_.push_back(duration<double, std::micro>(steady_clock::now() - deadline).count());
    }
  }
  // A reply waited for up to 2 s (in 0.1 s steps, to stop promptly); older
  // replies that turn up meanwhile are dropped; none at all: lost.
  void Pinger() {
    using namespace std::chrono;
    uint64_t buf[8] = {};
    const auto t0 = steady_clock::now();
    for (uint64_t k = 1; !stop_; ++k) {
      std::this_thread::sleep_until(t0 + milliseconds(20 * k));
      buf[0] = k;
      const auto sent = steady_clock::now();
      sendto(ping_, buf, sizeof buf, 0, reinterpret_cast<const sockaddr*>(&echo_addr_), sizeof echo_addr_);
      bool answered = false;
      while (!answered && !stop_ && steady_clock::now() - sent < seconds(2)) {
        uint64_t reply[8] = {};
        if (recv(ping_, reply, sizeof reply, 0) > 0 && reply[0] == k) answered = true;
      }
      if (answered)
        trips_.push_back(duration<double, std::micro>(steady_clock::now() - sent).count());
      else if (!stop_)
        ++lost_;
    }
  }

  std::atomic<bool> stop_{false};
  bool ok_ = false;
  int echo_ = -1, ping_ = -1;
  sockaddr_in echo_addr_{};
  // Each written by its own thread only, read after the joins.
  std::vector<double> late_, trips_;
  int lost_ = 0;
  std::vector<std::thread> threads_;
};

LaunchResult RunOnce(const BenchDdsOptions& o, const std::string& name, int robots, int per_process,
                     const std::string& clock, double seconds, const std::string& dds, const std::string& transport,
                     int rt_priority = 0, const std::string& security = "", const std::string& extra = "") {
  LaunchOptions l;
  l.security = security;
  l.rt_priority = rt_priority;
  l.network = o.network;
  l.out_dir = (std::filesystem::path(o.out_dir) / name).string();
  l.clock = clock;
  l.dds = dds;
  l.fast_transport = transport;
  l.robots_per_process = per_process;
  l.domain = o.domain;
  l.quiet = true;
  char over[256];
  std::snprintf(over, sizeof over,
                "formation { kind: LINE robots: %d minutes: %.6f course: \"two_lap\" loop_course: true seed: 1 }",
                robots, seconds / 60.0);
  l.overrides = {over};
  if (!extra.empty()) l.overrides.push_back(extra);
  std::cerr << "bench dds: " << name << " (" << robots - 1 << " followers, " << clock << ", " << seconds
            << " s simulated)...\n";
  return Launch(l);
}

// CPU and memory of the robot processes of a run.
std::pair<double, double> RobotCost(const LaunchResult& r) {
  double cpu = 0, rss = 0;
  int n = 0;
  for (const auto& p : r.processes)
    if (p.name.rfind("robot", 0) == 0) {
      cpu += p.cpu_seconds;
      rss += p.max_rss_mb;
      ++n;
    }
  return n ? std::pair{cpu / n, rss / n} : std::pair{0.0, 0.0};
}

double ProcessCpu(const LaunchResult& r, const std::string& name) {
  for (const auto& p : r.processes)
    if (p.name == name) return p.cpu_seconds;
  return 0;
}

}  // namespace

void BenchLockstep(const BenchDdsOptions& o);
void BenchHosted(const BenchDdsOptions& o);

namespace {

using Rows = std::vector<std::vector<std::string>>;

// The probe's two floors beside a run (or on the idle machine).
void AddProbeRows(Rows* floors, const FloorProbe::Result& f, const std::string& when) {
  floors->push_back({"probe: sleep loop, " + when, "-", std::to_string(f.sleep_ticks),
                     std::to_string(f.sleep_missed) + " (>20 ms late)", "-", "-", Fixed(f.sleep.p50, 0),
                     Fixed(f.sleep.p99, 0), Fixed(f.sleep.max, 0), "-", "-", "-", "-", "-"});
  floors->push_back({"probe: UDP round trip per 20 ms, 2 threads, " + when, "-",
                     std::to_string(f.trips) + " trips, " + std::to_string(f.lost) + " lost", "-", "-", "-",
                     Fixed(f.udp.p50, 0), Fixed(f.udp.p99, 0), Fixed(f.udp.max, 0), "-", "-", "-", "-", "-"});
}

// The floors on the idle machine first: the classic two, and the probe that
// then runs beside each run, for 10 s, so that a ratio compares like with like.
FloorProbe::Result IdleFloors(Rows* floors) {
  const auto [timer, timer_missed] = TimerFloor(1500);
  const Lat udp = UdpPingPong(20000);
  floors->push_back({"bare 20 ms sleep loop, idle machine (wake-up lateness)", "0", "1500",
                     std::to_string(timer_missed) + " (>20 ms late)", "-", "-", Fixed(timer.p50, 0), Fixed(timer.p99, 0),
                     Fixed(timer.max, 0), "-", "-", "-", "-", "-"});
  floors->push_back({"raw UDP ping-pong, 2 processes back to back, idle machine", "1", "20000 trips", "-", "-", "-",
                     Fixed(udp.p50, 0), Fixed(udp.p99, 0), Fixed(udp.max, 0), "-", "-", "-", "-", "-"});
  FloorProbe probe;
  std::this_thread::sleep_for(std::chrono::seconds(10));
  const FloorProbe::Result idle = probe.Stop();
  AddProbeRows(floors, idle, "idle machine");
  return idle;
}

std::vector<std::string> RealTimeRow(const std::string& name, int robots, const LaunchResult& r,
                                     const FloorProbe::Result& f, const FloorProbe::Result& idle) {
  const auto ratio = [](double a, double b) { return b > 0 ? Fixed(a / b, 1) + "x" : std::string("-"); };
  const auto& w = r.world;
  const auto [cpu, rss] = RobotCost(r);
  const double wall = w["wall_seconds"].get<double>();
  const double p50 = w["latency_us"]["p50"].get<double>(), p99 = w["latency_us"]["p99"].get<double>();
  return {name, std::to_string(robots), std::to_string(w["ticks"].get<uint64_t>()),
          std::to_string(w["late_actions"].get<uint64_t>()), std::to_string(w["late_arrivals"].get<uint64_t>()),
          std::to_string(w["missing_actions"].get<uint64_t>()), Fixed(p50, 0), Fixed(p99, 0),
          Fixed(w["latency_us"]["max"], 0), ratio(p50, f.udp.p50) + " (" + ratio(p50, idle.udp.p50) + " idle)",
          ratio(p99, f.sleep.p99) + " (" + ratio(p99, idle.sleep.p99) + " idle)", Fixed(100 * cpu / wall, 1),
          Fixed(rss, 1), Fixed(100 * ProcessCpu(r, "world") / wall, 1)};
}

// The round trip hop by hop, when the world measured it.
std::optional<std::vector<std::string>> HopRow(const std::string& name, const nlohmann::json& w) {
  const auto& h = w.value("hops_us", nlohmann::json());
  if (!h.is_object()) return std::nullopt;
  std::vector<std::string> row = {name, std::to_string(h["samples"].get<uint64_t>())};
  double sum = 0;
  for (const char* hop : {"world_write", "to_robot", "in_robot", "to_world"}) {
    row.push_back(Fixed(h[hop]["p50"], 0) + " / " + Fixed(h[hop]["p99"], 0));
    sum += h[hop]["p50"].get<double>();
  }
  row.push_back(Fixed(sum, 0) + " / " + Fixed(w["latency_us"]["p50"].get<double>(), 0));
  return row;
}
}  // namespace

void BenchDds(const BenchDdsOptions& o) {
  std::cout << "machine: " << std::thread::hardware_concurrency() << " cores; real time at 50 Hz; latency = world "
            << "publishes a reading -> the robot's action for it is back in the world\n\n";
  // (a) + (b) + (d)
  Rows rows = {{"transport", "robot procs", "ticks", "missed ticks (late)", "late arrivals", "missing", "p50 [us]",
                "p99 [us]", "max [us]", "p50 / UDP floor", "p99 / sleep floor", "robot CPU [% core]", "robot RSS [MB]",
                "world CPU [% core]"}};
  struct Cfg {
    std::string name, dds, transport;
    int rt = 0;
  };
  std::vector<Cfg> cfgs = {{"fastdds-shm", "fastdds", "shm"}, {"fastdds-udp", "fastdds", "udp"},
                           {"cyclonedds", "cyclonedds", ""}};
  if (o.rt_priority > 0) {
    cfgs.push_back({"fastdds-shm SCHED_FIFO", "fastdds", "shm", o.rt_priority});
    cfgs.push_back({"cyclonedds SCHED_FIFO", "cyclonedds", "", o.rt_priority});
  }
  Rows floors;
  const FloorProbe::Result idle = IdleFloors(&floors);
  Rows hops = {{"transport", "answers", "world comes to write the reading p50 / p99 [us]", "reading reaches the robot",
                "robot decides", "answer reaches the world", "sum of p50s / round trip p50"}};
  for (const auto& c : cfgs) {
    std::string dir = "rt-" + c.name;
    std::replace(dir.begin(), dir.end(), ' ', '-');
    FloorProbe probe;
    const LaunchResult r = RunOnce(o, dir, o.robots + 1, 1, "real-time", o.seconds, c.dds, c.transport, c.rt);
    const FloorProbe::Result f = probe.Stop();
    AddProbeRows(&floors, f, "during " + c.name);
    if (!r.world.is_object()) {
      rows.push_back({c.name, "failed: " + r.error});
      continue;
    }
    rows.push_back(RealTimeRow(c.name, o.robots, r, f, idle));
    if (auto h = HopRow(c.name, r.world)) hops.push_back(std::move(*h));
  }
  for (auto& f : floors) rows.push_back(std::move(f));
  PrintTable(rows);
  std::cout << "\nWhere the round trip goes (the world's and the robots' CLOCK_MONOTONIC, one machine; about 64 answers "
               "a tick):\n";
  PrintTable(hops);
  std::cout << "(missed ticks: robot-ticks stepped with the previous action because the new one was late; "
               "robot CPU is per robot process, over the whole run; the probe's floors during a run are measured over "
               "its whole launch, start-up and shutdown included, by threads at normal priority; ratios: a run's "
               "latency over the probe's floor beside that run, in brackets over the same probe on the idle machine)\n\n";
  BenchLockstep(o);
}

// (c) lockstep: a round trip per tick, robots one per process or hosted together.
void BenchLockstep(const BenchDdsOptions& o) {
  std::vector<std::vector<std::string>> lock = {{"setup", "robots", "robot procs", "ticks", "ticks/s", "robot-ticks/s",
                                                 "p50 [us]", "p99 [us]", "robot CPU [s/proc]", "robot RSS [MB/proc]"}};
  for (int procs : o.lockstep_procs) {
    const LaunchResult r = RunOnce(o, "lock-" + std::to_string(procs), procs + 1, 1, "lockstep", o.lockstep_seconds,
                                   "fastdds", "");
    if (!r.world.is_object()) continue;
    const auto& w = r.world;
    const auto [cpu, rss] = RobotCost(r);
    const double tps = w["ticks_per_second"].get<double>();
    lock.push_back({"1 robot per process", std::to_string(procs), std::to_string(procs), std::to_string(w["ticks"].get<uint64_t>()),
                    Fixed(tps, 0), Fixed(tps * procs, 0), Fixed(w["latency_us"]["p50"], 0), Fixed(w["latency_us"]["p99"], 0),
                    Fixed(cpu, 2), Fixed(rss, 1)});
  }
  PrintTable(lock);
  std::cout << "(lockstep on Fast DDS over UDP, the default transport; latency here is the same round trip, measured per robot)\n";
  if (o.hosted > 0) BenchHosted(o);
}

// (e) Many robots in few processes: a DDS sample per robot per tick each way
// (distributed { batch_hosted: false }, the old way) against one batch per
// host process per tick, in lockstep and in real time.
void BenchHosted(const BenchDdsOptions& o) {
  struct Setup {
    std::string name;
    int robots, procs;
    std::string clock;
    double seconds;
    bool batched;
  };
  const int n = o.hosted;
  const std::vector<Setup> setups = {
      {"a sample per robot", n, 1, "lockstep", o.hosted_unbatched_seconds, false},
      {"batched", n, 1, "lockstep", o.hosted_seconds, true},
      {"batched", n, 1, "real-time", o.hosted_rt_seconds, true},
      {"batched", n, o.hosted_procs, "real-time", o.hosted_rt_seconds, true},
  };
  std::vector<Setup> all = setups;
  if (o.hosted_large) all.push_back({"batched", 10 * n, o.hosted_procs, "lockstep", o.hosted_seconds, true});
  std::vector<std::vector<std::string>> rows = {{"setup", "robots", "robot procs", "clock", "ticks", "ticks/s",
                                                 "robot-ticks/s", "late", "missing", "p50 [us]", "p99 [us]",
                                                 "robot CPU [ms/tick/proc]", "robot RSS [MB/proc]", "world CPU [ms/tick]"}};
  for (const Setup& st : all) {
    if (st.seconds <= 0 || st.procs < 1) continue;
    const std::string tag = "hosted-" + std::to_string(st.robots) + "-" + std::to_string(st.procs) + "-" + st.clock +
                            (st.batched ? "" : "-unbatched");
    const LaunchResult r = RunOnce(o, tag, st.robots + 1, (st.robots + st.procs - 1) / st.procs, st.clock, st.seconds,
                                   "fastdds", "", 0, "", st.batched ? "" : "distributed { batch_hosted: false }");
    if (!r.world.is_object()) {
      rows.push_back({st.name, std::to_string(st.robots), std::to_string(st.procs), st.clock, "failed: " + r.error});
      continue;
    }
    const auto& w = r.world;
    const auto [cpu, rss] = RobotCost(r);
    const double ticks = static_cast<double>(w["ticks"].get<uint64_t>());
    const double tps = w["ticks_per_second"].get<double>();
    const auto per_tick_ms = [&](double s) { return ticks > 0 ? Fixed(1e3 * s / ticks, 2) : "-"; };
    rows.push_back({st.name, std::to_string(st.robots), std::to_string(st.procs), st.clock, Fixed(ticks, 0), Fixed(tps, 1),
                    Fixed(tps * st.robots, 0), std::to_string(w["late_actions"].get<uint64_t>()),
                    std::to_string(w["missing_actions"].get<uint64_t>()), Fixed(w["latency_us"]["p50"], 0),
                    Fixed(w["latency_us"]["p99"], 0), per_tick_ms(cpu), Fixed(rss, 1), per_tick_ms(ProcessCpu(r, "world"))});
  }
  PrintTable(rows);
  std::cout << "(Fast DDS over UDP; late/missing: robot-ticks stepped with the previous action / none; CPU over the "
               "whole run, start-up included, divided by its ticks)\n";
}

namespace {

struct SecurityMode {
  std::string dds, name, keystore;
  std::vector<double> p50 = {}, p99 = {}, tps = {}, late = {}, ready = {};
};

// "off" and a keystore per protection (tools/make-certs), in o.out_dir.
std::vector<std::pair<std::string, std::string>> MakeKeystores(const BenchSecurityOptions& o) {
  namespace fs = std::filesystem;
  const std::string make_certs = DataFile("bin/make-certs");
  std::vector<std::pair<std::string, std::string>> keystores = {{"off", ""}};
  for (const char* p : {"sign", "mixed", "encrypt"}) {
    const std::string dir = (fs::path(o.out_dir) / (std::string("keys-") + p)).string();
    if (dir.find('\'') != std::string::npos)
      throw std::invalid_argument("--security-out " + o.out_dir + ": expected a folder name without a single quote");
    const std::string cmd = make_certs + " '" + dir + "' --robots " + std::to_string(o.robots) + " --farm 0 --protection " +
                            p + " > /dev/null";
    if (std::system(cmd.c_str()) != 0) throw std::runtime_error("bench security: " + cmd + " failed");
    keystores.push_back({p, dir});
  }
  return keystores;
}

// One round: a real-time and a lockstep run of the mode.
void MeasureSecurityMode(const BenchSecurityOptions& o, const BenchDdsOptions& d, int round, SecurityMode* m) {
  const std::string tag = m->dds + "-" + m->name + "-" + std::to_string(round);
  const std::string transport = m->dds == "fastdds" ? "udp" : "";
  const LaunchResult rt = RunOnce(d, "rt-" + tag, o.robots + 1, 1, "real-time", o.seconds, m->dds, transport, 0, m->keystore);
  if (rt.world.is_object()) {
    m->p50.push_back(rt.world["latency_us"]["p50"].get<double>());
    m->p99.push_back(rt.world["latency_us"]["p99"].get<double>());
    m->late.push_back(static_cast<double>(rt.world["late_actions"].get<uint64_t>()));
  }
  const LaunchResult ls =
      RunOnce(d, "lock-" + tag, o.robots + 1, 1, "lockstep", o.lockstep_seconds, m->dds, transport, 0, m->keystore);
  if (ls.world.is_object()) {
    m->tps.push_back(ls.world["ticks_per_second"].get<double>());
    if (ls.world.contains("start_wait_seconds")) m->ready.push_back(ls.world["start_wait_seconds"].get<double>());
  }
}

void PrintSecurity(const BenchSecurityOptions& o, const std::vector<SecurityMode>& modes) {
  std::cout << "machine: " << std::thread::hardware_concurrency() << " cores; " << o.robots
            << " follower processes (Fast DDS over UDP); medians over " << o.rounds
            << " interleaved rounds (each setting once per round)\n\n";
  std::vector<std::vector<std::string>> rows = {{"dds", "security", "runs", "real-time p50 [us]", "p99 [us]", "p50 / off",
                                                 "late actions", "lockstep ticks/s", "ticks/s / off", "start wait [s]"}};
  const auto med = [](std::vector<double> v) { return v.empty() ? 0.0 : Median(v); };
  double off_p50 = 0, off_tps = 0;
  for (const SecurityMode& m : modes) {
    const double p50 = med(m.p50), tps = med(m.tps);
    if (m.name == "off") off_p50 = p50, off_tps = tps;  // each DDS's rows start with its own "off"
    rows.push_back({m.dds, m.name == "off" ? "off" : m.name + " (" + m.keystore + ")",
                    std::to_string(m.p50.size()) + "+" + std::to_string(m.tps.size()), Fixed(p50, 0), Fixed(med(m.p99), 0),
                    off_p50 > 0 ? Fixed(p50 / off_p50, 2) : "-", Fixed(med(m.late), 0), Fixed(tps, 0),
                    off_tps > 0 ? Fixed(tps / off_tps, 2) : "-", m.ready.empty() ? "-" : Fixed(med(m.ready), 2)});
  }
  PrintTable(rows);
  std::cout << "(latency = the world publishes a reading -> the robot's action for it is back in the world, at 50 Hz; "
               "sign: every RTPS message signed; mixed: that, and the payloads of controllers and memories encrypted; "
               "encrypt: every RTPS message encrypted; ratios against the same DDS with security off; start wait: since "
               "the world's last start, so a world that joined again counts from then)\n";
}

}  // namespace

void BenchSecurity(const BenchSecurityOptions& o) {
  std::vector<SecurityMode> modes;
  const auto keystores = MakeKeystores(o);
  for (const std::string& dds : o.dds)
    for (const auto& [name, dir] : keystores) modes.push_back({dds, name, dir});
  BenchDdsOptions d;
  d.network = o.network;
  d.out_dir = o.out_dir;
  d.domain = o.domain;
  // Interleaved, so that the machine's drift falls on every setting alike.
  for (int round = 1; round <= o.rounds; ++round)
    for (SecurityMode& m : modes) MeasureSecurityMode(o, d, round, &m);
  PrintSecurity(o, modes);
}

namespace {

struct RecordMode {
  std::string name;
  std::vector<std::string> topics;  // empty: no recorder
  std::vector<double> tps = {}, p50 = {}, p99 = {}, cpu = {}, mb = {};
  uint64_t lost = 0, runs = 0;
};

// (robot, tick) pairs of readings and actions the recording lacks: a
// repeated sample does not hide a lost one.
uint64_t LostInRecording(const std::string& path, uint64_t robots, uint64_t ticks) {
  record::RecordingReader reader(path);
  const record::Summary s = record::Summarize(reader);
  uint64_t lost = 0;
  for (const auto& t : s.topics)
    if (t.name == "shoal/sensor" || t.name == "shoal/action")
      lost += robots * ticks - std::min<uint64_t>(t.distinct_ticks, robots * ticks);
  return lost;
}

void MeasureRecordMode(const BenchRecordOptions& o, int round, RecordMode* m) {
  const std::string name = (m->topics.empty() ? "none" : m->topics.size() == 1 ? "all" : "inputs") + std::string("-") +
                           std::to_string(round);
  LaunchOptions l;
  l.network = o.network;
  l.out_dir = (std::filesystem::path(o.out_dir) / name).string();
  l.clock = "lockstep";
  l.domain = o.domain;
  l.quiet = true;
  char over[256];
  std::snprintf(over, sizeof over, "formation { kind: LINE robots: %d minutes: %.6f course: \"two_lap\" seed: 1 }",
                o.robots + 1, o.lockstep_seconds / 60.0);
  // The same start delay in every case: only the recorder differs.
  l.overrides = {over, "distributed { start_delay_s: 1 }"};
  if (!m->topics.empty()) {
    l.record = (std::filesystem::path(l.out_dir) / "session.rec").string();
    l.record_topics = m->topics;
  }
  std::cerr << "bench record: " << name << "...\n";
  const LaunchResult r = Launch(l);
  if (!r.world.is_object()) return;
  ++m->runs;
  m->tps.push_back(r.world["ticks_per_second"].get<double>());
  m->p50.push_back(r.world["latency_us"]["p50"].get<double>());
  m->p99.push_back(r.world["latency_us"]["p99"].get<double>());
  if (l.record.empty()) return;
  m->cpu.push_back(ProcessCpu(r, "recorder"));
  try {
    m->lost += LostInRecording(l.record, static_cast<uint64_t>(o.robots), r.world["ticks"].get<uint64_t>());
    m->mb.push_back(static_cast<double>(std::filesystem::file_size(l.record)) / 1e6);
  } catch (const std::exception& e) {
    std::cerr << "bench record: " << e.what() << "\n";
  }
}

void PrintRecordBench(const BenchRecordOptions& o, const std::vector<RecordMode>& modes) {
  std::cout << "machine: " << std::thread::hardware_concurrency() << " cores; " << o.robots
            << " follower processes in lockstep, " << o.lockstep_seconds << " s simulated; medians over " << o.rounds
            << " interleaved rounds\n\n";
  std::vector<std::vector<std::string>> rows = {{"recorder", "runs", "ticks/s", "/ none", "p50 [us]", "/ none",
                                                 "p99 [us]", "recorder CPU [s]", "file [MB]", "readings+actions lost"}};
  const auto med = [](std::vector<double> v) { return v.empty() ? 0.0 : Median(v); };
  const double tps0 = med(modes[0].tps), p500 = med(modes[0].p50);
  for (const RecordMode& m : modes) {
    const bool rec = !m.topics.empty();
    rows.push_back({m.name, std::to_string(m.runs), Fixed(med(m.tps), 0), tps0 > 0 ? Fixed(med(m.tps) / tps0, 2) : "-",
                    Fixed(med(m.p50), 0), p500 > 0 ? Fixed(med(m.p50) / p500, 2) : "-", Fixed(med(m.p99), 0),
                    rec ? Fixed(med(m.cpu), 2) : "-", rec ? Fixed(med(m.mb), 2) : "-",
                    rec ? std::to_string(m.lost) : "-"});
  }
  PrintTable(rows);
  std::cout << "(latency: the world publishes a reading -> the robot's action for it is back in the world; inputs and "
               "actions: sensor, action, world_clock, formation, controller; lost: readings and actions of the "
               "followers that the recordings lack, summed over the rounds)\n";
}

}  // namespace

void BenchRecord(const BenchRecordOptions& o) {
  std::vector<RecordMode> modes = {{"none", {}},
                                   {"all " + std::to_string(record::AllTopics().size()) + " topics", {"all"}},
                                   {"inputs and actions", {"sensor", "action", "world_clock", "formation", "controller"}}};
  for (int round = 1; round <= o.rounds; ++round)
    for (RecordMode& m : modes) MeasureRecordMode(o, round, &m);
  PrintRecordBench(o, modes);
}

}  // namespace shoal::cli
