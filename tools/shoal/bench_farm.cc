// shoal bench farm: the learning farm's latency and throughput, with real
// shoal-farm processes on this host. Prints tables; never fails on timing.
//  - memory upload -> controller pushed, per learner, one request at a time;
//  - jobs per minute with 1 and 2 workers while many robots ask at once;
//  - the extra delay a worker SIGKILLed in the middle of a job costs.
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>
#include <thread>

#include "common/evaluate/explore.h"
#include "common/learn/registry.h"
#include "services/common/service.h"
#include "tools/shoal/bench_farm.h"
#include "tools/shoal/report.h"

namespace shoal::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

pid_t SpawnWorker(const BenchFarmOptions& o, int id, const std::string& tag) {
  const std::string bin = (fs::read_symlink("/proc/self/exe").parent_path() / "shoal-farm").string();
  const std::string spool = o.out_dir + "/" + tag + "/spool-" + std::to_string(id);
  const std::string log = o.out_dir + "/" + tag + "/farm-" + std::to_string(id) + ".log";
  // A fresh spool per run: a spool that already answered these request ids
  // would answer again from its files, which is no measurement.
  fs::remove_all(spool);
  fs::create_directories(o.out_dir + "/" + tag);
  const pid_t pid = fork();
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (FILE* f = std::freopen(log.c_str(), "w", stderr)) (void)f;
    execl(bin.c_str(), bin.c_str(), "--worker", std::to_string(id).c_str(), "--spool", spool.c_str(), "--domain",
          std::to_string(o.domain).c_str(), "--max-queued-per-robot", "100", "--quiet", static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

void Stop(std::vector<pid_t>& pids) {
  for (pid_t p : pids) kill(p, SIGINT);
  for (pid_t p : pids) waitpid(p, nullptr, 0);
  pids.clear();
}

service::DdsOptions BenchDds(int domain) {
  service::DdsOptions d;
  d.domain = domain;
  return d;
}

// One participant in the robots' place: uploads, asks, and notes when each
// request's controller arrives and which worker ran it.
class Asker {
 public:
  explicit Asker(const BenchFarmOptions& o)
      : dds_(service::MakeParticipant(BenchDds(o.domain), "shoal-bench-farm")),
        memory_w_(dds_->CreateWriter(transport::topics::kMemory)),
        request_w_(dds_->CreateWriter(transport::topics::kLearnRequest)),
        status_r_(dds_->CreateReader(transport::topics::kLearnStatus)),
        controller_r_(dds_->CreateReader(transport::topics::kController)),
        beat_r_(dds_->CreateReader(transport::topics::kFarmWorker)) {}

  bool WaitForWorkers(size_t n, double timeout_s) {
    std::set<uint32_t> heard;
    const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_s));
    // Volatile writers: a sample written before a reader matched never reaches it.
    while ((heard.size() < n || memory_w_.matched() < static_cast<int>(n) || request_w_.matched() < static_cast<int>(n)) &&
           Clock::now() < end) {
      // Ready: past its startup listening, so the first job's figure is not that wait.
      beat_r_.ForEach([&](const msg::FarmWorker& b) {
        if (b.ready) heard.insert(b.worker_id);
      });
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return heard.size() >= n;
  }

  uint64_t Ask(uint32_t robot, const memory::MemoryFile& m, const std::string& learner, const std::string& params) {
    msg::LearnRequest q;
    q.robot_id = robot;
    q.request_id = (uint64_t{robot} << 40) | ++seq_;
    q.memory_id = q.request_id;
    q.algorithm = learner;
    q.parameters = params;
    q.seed = seq_;
    q.version = seq_ + 1;
    msg::RecentMemory w = service::ToWire(m, q.memory_id, 0);
    w.robot_id = robot;
    memory_w_.Write(w);
    request_w_.Write(q);
    sent_[q.request_id] = Clock::now();
    return q.request_id;
  }

  // Until every request in `ids` has its controller or failed, or timeout_s.
  void Collect(const std::set<uint64_t>& ids, double timeout_s) {
    const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_s));
    auto open = [&] {
      for (uint64_t id : ids)
        if (!done_.contains(id) && !failed_.contains(id)) return true;
      return false;
    };
    while (open() && Clock::now() < end) {
      controller_r_.ForEach([&](const msg::Controller& c) { done_.try_emplace(c.request_id, Clock::now()); });
      status_r_.ForEach([&](const msg::LearnStatus& s) {
        if (s.state == msg::LearnState::kRunning) runner_[s.request_id] = s.worker;
        if (s.state == msg::LearnState::kFailed) failed_[s.request_id] = s.message;
      });
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }

  std::optional<double> Latency(uint64_t id) const {
    auto it = done_.find(id);
    if (it == done_.end()) return std::nullopt;
    return Seconds(it->second - sent_.at(id));
  }
  std::string Runner(uint64_t id) const { return runner_.contains(id) ? runner_.at(id) : ""; }
  std::string Failure(uint64_t id) const { return failed_.contains(id) ? failed_.at(id) : ""; }

 private:
  std::unique_ptr<transport::Participant> dds_;
  transport::Writer<msg::RecentMemory> memory_w_;
  transport::Writer<msg::LearnRequest> request_w_;
  transport::Reader<msg::LearnStatus> status_r_;
  transport::Reader<msg::Controller> controller_r_;
  transport::Reader<msg::FarmWorker> beat_r_;
  uint64_t seq_ = 0;
  std::map<uint64_t, Clock::time_point> sent_, done_;
  std::map<uint64_t, std::string> runner_, failed_;
};

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
}

void LatencyTable(const BenchFarmOptions& o, const memory::MemoryFile& m) {
  std::vector<pid_t> pids{SpawnWorker(o, 1, "latency")};
  Asker a(o);
  if (!a.WaitForWorkers(1, 20)) throw std::runtime_error("bench farm: the worker never came up (see its log)");
  std::vector<std::vector<std::string>> rows = {{"learner", "requests", "median [s]", "p99 [s]", "failed"}};
  std::vector<std::string> learners = learn::LearnerNames(learn::LearnerInput::kMemory);
  learners.push_back("ga-sim");
  for (const std::string& l : learners) {
    std::vector<double> lat;
    std::string failed;
    for (int i = 0; i < o.repeats; ++i) {
      const uint64_t id = a.Ask(1, m, l, "");
      a.Collect({id}, 600);
      if (auto s = a.Latency(id)) lat.push_back(*s);
      else failed = a.Failure(id).empty() ? "timeout" : a.Failure(id);
    }
    rows.push_back({l, std::to_string(lat.size()), Fixed(Median(lat), 2), Fixed(Quantile(lat, 0.99), 2),
                    failed.empty() ? "-" : failed});
  }
  Stop(pids);
  std::cout << "memory upload -> controller pushed, " << m.pairs.size() << " pairs, one request at a time, 1 worker "
            << "(each learner at its registry defaults)\n";
  PrintTable(rows);
}

void ThroughputTable(const BenchFarmOptions& o, const memory::MemoryFile& m) {
  std::vector<std::vector<std::string>> rows = {{"workers", "requests", "wall [s]", "jobs/min", "median latency [s]", "max [s]"}};
  for (int workers : o.workers) {
    std::vector<pid_t> pids;
    for (int w = 1; w <= workers; ++w) pids.push_back(SpawnWorker(o, w, "throughput-" + std::to_string(workers)));
    Asker a(o);
    if (!a.WaitForWorkers(static_cast<size_t>(workers), 20)) throw std::runtime_error("bench farm: workers never came up");
    const auto t0 = Clock::now();
    std::set<uint64_t> ids;
    for (int r = 1; r <= o.robots; ++r) ids.insert(a.Ask(static_cast<uint32_t>(r), m, o.learner, o.parameters));
    a.Collect(ids, 1800);
    const double wall = Seconds(Clock::now() - t0);
    std::vector<double> lat;
    for (uint64_t id : ids)
      if (auto s = a.Latency(id)) lat.push_back(*s);
    rows.push_back({std::to_string(workers), std::to_string(lat.size()) + " of " + std::to_string(ids.size()),
                    Fixed(wall, 1), Fixed(60.0 * static_cast<double>(lat.size()) / wall, 1), Fixed(Median(lat), 2),
                    Fixed(lat.empty() ? 0 : *std::max_element(lat.begin(), lat.end()), 2)});
    Stop(pids);
  }
  std::cout << "\n" << o.robots << " robots ask at once (" << o.learner << (o.parameters.empty() ? "" : " " + o.parameters)
            << ")\n";
  PrintTable(rows);
}

void KillTable(const BenchFarmOptions& o, const memory::MemoryFile& m) {
  std::vector<std::vector<std::string>> rows = {{"run", "upload -> controller [s]", "ran on"}};
  for (bool kill_owner : {false, true}) {
    const std::string tag = kill_owner ? "kill" : "undisturbed";
    std::vector<pid_t> pids{SpawnWorker(o, 1, tag), SpawnWorker(o, 2, tag)};
    Asker a(o);
    if (!a.WaitForWorkers(2, 20)) throw std::runtime_error("bench farm: workers never came up");
    const uint64_t id = a.Ask(7, m, "ga-sim", o.slow_parameters);
    std::string first;
    for (int i = 0; i < 500 && first.empty(); ++i) {
      a.Collect({id}, 0.02);
      first = a.Runner(id);
    }
    if (kill_owner && !first.empty()) {
      std::this_thread::sleep_for(std::chrono::duration<double>(o.kill_after_s));
      kill(pids[first.back() == '1' ? 0 : 1], SIGKILL);
    }
    a.Collect({id}, 600);
    const auto s = a.Latency(id);
    rows.push_back({kill_owner ? "owner SIGKILLed " + Fixed(o.kill_after_s, 1) + " s into its run" : "undisturbed",
                    s ? Fixed(*s, 2) : "no controller", a.Runner(id)});
    Stop(pids);
  }
  std::cout << "\nA worker killed mid-job (ga-sim " << o.slow_parameters << ", 2 workers, deadline 1.5 s)\n";
  PrintTable(rows);
}

}  // namespace

void BenchFarm(const BenchFarmOptions& o) {
  memory::MemoryFile m;
  m.pairs = evaluate::PurposefulMemory(static_cast<double>(o.pairs) * 0.02, 1);
  fs::create_directories(o.out_dir);
  LatencyTable(o, m);
  ThroughputTable(o, m);
  KillTable(o, m);
  std::cout << "workers' logs and spools: " << o.out_dir << "/\n";
}

}  // namespace shoal::cli
