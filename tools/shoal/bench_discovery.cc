// shoal bench discovery: how long N participants take to find each other,
// and what each costs in memory and CPU, at 20, 100 and 200 participants.
// Every participant is a process of this binary with a single robot's
// endpoints; all of them write and read robot statuses, as robots do, so each
// must match every other one. Prints a table; never fails on timing.
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include "common/base/stats.h"
#include "common/base/text.h"
#include "common/transport/topics.h"
#include "common/transport/transport.h"
#include "tools/shoal/bench_dds.h"
#include "tools/shoal/report.h"

namespace shoal::cli {
namespace fs = std::filesystem;
namespace {

constexpr uint16_t kServerPort = 11888;
// The role must be in the profile too: a profile without it makes the tool's
// participant a plain (SIMPLE) one.
constexpr char kServerProfile[] = R"(<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <participant profile_name="shoal_discovery_server" is_default_profile="true">
      <rtps>
        <sendSocketBufferSize>4194304</sendSocketBufferSize>
        <listenSocketBufferSize>4194304</listenSocketBufferSize>
        <builtin><discovery_config><discoveryProtocol>SERVER</discoveryProtocol></discovery_config></builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
)";

// CLOCK_MONOTONIC: the same clock in every process of the machine.
int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double RssMb() {
  std::ifstream in("/proc/self/statm");
  long pages = 0, resident = 0;
  in >> pages >> resident;
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

double CpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec) / 1e6;
}

struct PeerReport {
  int64_t created_ns = 0, matched_ns = 0;  // matched 0: never matched every peer
  double rss_created_mb = 0, rss_matched_mb = 0, cpu_s = 0;
  int writer_matched = 0, reader_matched = 0;
};

PeerReport ReadReport(const fs::path& p) {
  PeerReport r;
  std::ifstream in(p);
  in >> r.created_ns >> r.matched_ns >> r.rss_created_mb >> r.rss_matched_mb >> r.cpu_s >> r.writer_matched >> r.reader_matched;
  return r;
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size() - 1) + 0.5))];
}

}  // namespace

int DiscoveryPeer(const DiscoveryPeerOptions& o) {
  namespace topics = transport::topics;
  const auto id = static_cast<uint32_t>(o.index + 1);
  // "fastdds-server": Fast DDS as a client of the discovery server the bench
  // started on this machine, instead of multicast discovery.
  transport::ParticipantOptions po(transport::ParseBackend(o.dds == "fastdds-server" ? "fastdds" : o.dds), o.domain,
                                   "discovery-" + std::to_string(id));
  if (o.dds == "fastdds-server") po.discovery_server = transport::DiscoveryServer{"127.0.0.1", kServerPort};
  auto p = transport::Participant::Create(po);
  const int64_t created = NowNs();
  // A single robot's endpoints (services/robot): what it reads for itself
  // alone is filtered to its id, as the robot's own readers are.
  const auto mine = transport::RobotFilter::Of({id});
  auto status_w = p->CreateWriter(topics::kRobotStatus);
  auto status_r = p->CreateReader(topics::kRobotStatus);
  auto action_w = p->CreateWriter(topics::kAction);
  auto memory_w = p->CreateWriter(topics::kMemory);
  auto ask_w = p->CreateWriter(topics::kLearnRequest);
  auto sensor_r = p->CreateReader(topics::kSensor, nullptr, &mine);
  auto formation_r = p->CreateReader(topics::kFormation, nullptr, &mine);
  auto controller_r = p->CreateReader(topics::kController, nullptr, &mine);
  auto clock_r = p->CreateReader(topics::kWorldClock);
  auto learn_r = p->CreateReader(topics::kLearnStatus, nullptr, &mine);
  const double rss_created = RssMb();  // with its endpoints: what matching adds is beyond this
  // Each status endpoint matches its own participant's too: n in all.
  const int64_t until = created + static_cast<int64_t>(o.timeout_s * 1e9);
  int64_t matched = 0;
  while (NowNs() < until) {
    if (status_w.matched() >= o.participants && status_r.matched() >= o.participants) {
      matched = NowNs();
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const double rss_matched = RssMb(), cpu = CpuSeconds();
  const std::string tmp = o.report + ".tmp";
  {
    std::ofstream out(tmp);
    out << created << ' ' << matched << ' ' << rss_created << ' ' << rss_matched << ' ' << cpu << ' '
        << status_w.matched() << ' ' << status_r.matched() << '\n';
    if (!out) {
      std::cerr << "bench discovery: cannot write " << tmp << "\n";
      return 1;
    }
  }
  fs::rename(tmp, o.report);
  // Stay until told to go: a peer that left would be missed by the slower ones.
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  sigprocmask(SIG_BLOCK, &set, nullptr);
  timespec wait{static_cast<time_t>(o.timeout_s) + 30, 0};
  sigtimedwait(&set, nullptr, &wait);
  return matched ? 0 : 3;
}

// The discovery server for a group, or 0 when it does not start (skipped).
pid_t StartServer(const fs::path& dir) {
  // With the system's 208 KiB socket buffers the server dropped 179 000
  // datagrams in its first 50 s at 200 clients and matched no one; its
  // profile asks for 4 MiB, as shoal's participants do.
  const std::string profile = (dir / "server.xml").string();
  std::ofstream(profile) << kServerProfile;
  // Its id is the address's last byte (the transport's rule): 1 for 127.0.0.1.
  const pid_t server = fork();
  if (server == 0) {
    const std::string port = std::to_string(kServerPort), log = (dir / "server.log").string();
    if (FILE* f = std::freopen(log.c_str(), "w", stdout); f == nullptr) _exit(127);
    execlp("fast-discovery-server", "fast-discovery-server", "-i", "1", "-l", "127.0.0.1", "-p", port.c_str(), "-x",
           profile.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  int status = 0;
  if (server < 0 || waitpid(server, &status, WNOHANG) != 0) return 0;
  return server;
}

// Peer i of n: this program again, with its own log (what the middleware
// says, an assertion, is counted per group).
pid_t SpawnPeer(const fs::path& exe, int i, int n, const std::string& dds, int domain, const fs::path& dir,
                double timeout_s) {
  const std::vector<std::string> argv = {exe.string(), "bench", "discovery", "--discovery-peer-of", std::to_string(n),
                                         "--discovery-peer-index", std::to_string(i), "--discovery-dds", dds,
                                         "--discovery-domain", std::to_string(domain), "--discovery-report",
                                         (dir / ("peer-" + std::to_string(i))).string(), "--discovery-timeout",
                                         Fixed(timeout_s, 1)};
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("bench discovery: cannot fork");
  if (pid > 0) return pid;
  const std::string log = (dir / ("peer-" + std::to_string(i) + ".log")).string();
  if (const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644); fd >= 0) {
    dup2(fd, STDOUT_FILENO);
    dup2(fd, STDERR_FILENO);
    close(fd);
  }
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  execv(args[0], args.data());
  _exit(127);
}

// Waits for every report (or the timeout), stops the peers and the server;
// the peers killed by a signal of their own (SIGABRT), not the bench's SIGTERM.
int StopGroup(const std::vector<pid_t>& pids, pid_t server, const fs::path& dir, int n, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s + 10);
  const auto reported = [&] {
    int k = 0;
    for (int i = 0; i < n; ++i) k += fs::exists(dir / ("peer-" + std::to_string(i)));
    return k;
  };
  while (reported() < n && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  for (pid_t pid : pids) kill(pid, SIGTERM);
  int crashed = 0;
  for (pid_t pid : pids) {
    int status = 0;
    waitpid(pid, &status, 0);
    crashed += WIFSIGNALED(status) && WTERMSIG(status) != SIGTERM;
  }
  if (server > 0) {
    kill(server, SIGTERM);
    waitpid(server, nullptr, 0);
  }
  return crashed;
}

std::vector<std::string> GroupRow(const std::string& dds, int n, const std::vector<PeerReport>& peers, int crashed) {
  int64_t first = INT64_MAX, last = 0, all = 0;
  int unmatched = n - static_cast<int>(peers.size());
  std::vector<double> each, rss0, rss1, cpu, known;
  for (const PeerReport& r : peers) {
    first = std::min(first, r.created_ns);
    last = std::max(last, r.created_ns);
    rss0.push_back(r.rss_created_mb);
    rss1.push_back(r.rss_matched_mb);
    cpu.push_back(r.cpu_s);
    known.push_back(std::min(r.writer_matched, r.reader_matched));
    if (r.matched_ns == 0) {
      ++unmatched;
      continue;
    }
    all = std::max(all, r.matched_ns);
    each.push_back(static_cast<double>(r.matched_ns - r.created_ns) / 1e9);
  }
  const bool complete = unmatched == 0 && !peers.empty();
  const double growth_kb = n > 1 ? (Median(rss1) - Median(rss0)) * 1024.0 / (n - 1) : 0;
  return {dds, std::to_string(n), peers.empty() ? "-" : Fixed(static_cast<double>(last - first) / 1e9, 2),
          complete ? Fixed(static_cast<double>(all - last) / 1e9, 2) : "not all (" + std::to_string(unmatched) + ")",
          Fixed(Quantile(each, 0.5), 2) + " / " + Fixed(Quantile(each, 1.0), 2), std::to_string(unmatched),
          Fixed(Quantile(known, 0.5), 0) + " / " + Fixed(Quantile(known, 0.0), 0) + " of " + std::to_string(n),
          std::to_string(crashed), Fixed(Median(rss0), 1) + " / " + Fixed(Median(rss1), 1), Fixed(growth_kb, 0),
          Fixed(Median(cpu), 2)};
}

void BenchDiscovery(const BenchDiscoveryOptions& o) {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("bench discovery: cannot find this program (/proc/self/exe): " + ec.message());
  std::cout << "\nDiscovery: N processes, each one participant with a robot's endpoints (10), all writing and reading "
               "robot statuses (so each must match all N), on one machine; fastdds-server: Fast DDS through a discovery server, "
               "the others by multicast\n";
  std::vector<std::vector<std::string>> rows = {
      {"dds", "participants", "start span [s]", "all matched after the last start [s]", "each: start to all matched p50 / max [s]",
       "unmatched", "matched at the end, p50 / min", "crashed", "RSS before / after matching [MB]", "RSS growth per other participant [kB]", "CPU to match, each p50 [s]"}};
  int domain = o.domain;
  for (const std::string& dds : o.dds)
    for (int n : o.participants) {
      const fs::path dir = fs::path(o.out_dir) / (dds + "-" + std::to_string(n));
      fs::remove_all(dir, ec);
      fs::create_directories(dir);
      pid_t server = 0;
      if (dds == "fastdds-server" && (server = StartServer(dir)) == 0) {
        std::cout << "  " << dds << ": fast-discovery-server did not start (fastdds-tools; tools/install-deps installs it); skipped\n";
        continue;
      }
      std::vector<pid_t> pids;
      for (int i = 0; i < n; ++i) pids.push_back(SpawnPeer(exe, i, n, dds, domain, dir, o.timeout_s));
      const int crashed = StopGroup(pids, server, dir, n, o.timeout_s);
      std::vector<PeerReport> peers;
      for (int i = 0; i < n; ++i)
        if (fs::path f = dir / ("peer-" + std::to_string(i)); fs::exists(f)) peers.push_back(ReadReport(f));
      rows.push_back(GroupRow(dds, n, peers, crashed));
      domain += 3;  // a fresh domain, clear of the last group's ports
      std::cout << "  " << dds << ", " << n << " participants done\n" << std::flush;
    }
  PrintTable(rows);
}

}  // namespace shoal::cli
