#include "tools/shoal/launch.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>

#include <google/protobuf/text_format.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include "common/base/atomic_file.h"
#include "common/config/config.h"
#include "common/security/keystore.h"

namespace shoal::cli {
namespace {

namespace fs = std::filesystem;

volatile std::sig_atomic_t g_interrupted = 0;
void OnInterrupt(int) { g_interrupted = 1; }

std::string SelfDir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? "." : exe.parent_path().string();
}

struct Child {
  ProcessOutcome out;
  bool running = false;
};

// fork + exec with stdout/stderr into `log` (or the terminal if empty); the
// child dies with its parent, so a killed launcher leaves no orphans.
Child Spawn(const std::string& name, const std::vector<std::string>& argv, const std::string& log) {
  Child c;
  c.out.name = name;
  c.out.log = log;
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("cannot fork for " + name);
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (!log.empty()) {
      const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) {
        dup2(fd, STDOUT_FILENO);
        dup2(fd, STDERR_FILENO);
        close(fd);
      }
      const int devnull = open("/dev/null", O_RDONLY);
      if (devnull >= 0) dup2(devnull, STDIN_FILENO);
    }
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    std::fprintf(stderr, "cannot run %s: %s\n", args[0], std::strerror(errno));
    _exit(127);
  }
  c.out.pid = pid;
  c.running = true;
  return c;
}

int Decode(int status) { return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status); }

}  // namespace

namespace {

// Loads and checks the whole scenario, so a bad file fails before anything
// starts, and writes the one every process reads. Returns its path.
std::string PrepareScenario(const LaunchOptions& o, int* robots, int* per_process, int* domain, std::string* security) {
  config::LoadedScenario s = config::LoadScenario(o.scenario);
  for (const std::string& text : o.overrides) config::ApplyOverrides(text, &s);
  const config::Source fsrc = s.source->Nested(s.msg, "formation");
  *robots = config::ToFormationParams(s.msg.formation(), fsrc).robots;
  (void)config::ToLeaderPlan(s.msg.formation(), fsrc);
  // The robots' own sections: a bad one would stop every robot after the world is up.
  (void)config::ToDeliberatorParams(s.msg.anytime(), s.source->Nested(s.msg, "anytime"));
  (void)config::ToRobotGraphParams(s.msg.anytime(), s.source->Nested(s.msg, "anytime"));
  auto& f = *s.msg.mutable_formation();
  if (f.leader_case() == proto::FormationConfig::kCourse && !config::IsCourseName(f.course()))
    f.set_course(fs::absolute(fs::path(s.source->dir()) / f.course()).lexically_normal().string());
  if (o.domain >= 0) s.msg.mutable_distributed()->set_domain(o.domain);
  if (o.robots_per_process > 0) s.msg.mutable_distributed()->set_robots_per_process(o.robots_per_process);
  // Discovery of the recorder by a world under load took 0.3 s here: a
  // second before tick 0 keeps the first ticks in the recording.
  if (!o.record.empty() && !s.msg.distributed().has_start_delay_s()) s.msg.mutable_distributed()->set_start_delay_s(1);
  const config::DistributedParams d = config::ToDistributedParams(s.msg.distributed(), s.source->Nested(s.msg, "distributed"));
  *per_process = d.robots_per_process;
  *domain = d.domain;
  // --security wins over distributed { security }; the copy written below
  // names the keystore absolutely, since it sits in another folder.
  *security = !o.security.empty() ? fs::absolute(o.security).string()
              : d.security.empty()  ? ""
                                    : security::CheckKeystoreFolder(d.security, d.security_where);
  if (security->empty()) s.msg.mutable_distributed()->clear_security();
  else s.msg.mutable_distributed()->set_security(*security);
  fs::create_directories(o.out_dir);
  const std::string path = (fs::path(o.out_dir) / "scenario.txtpb").string();
  std::string text;
  google::protobuf::TextFormat::PrintToString(s.msg, &text);
  WriteFileAtomic(path, "# The scenario this run used (written by shoal launch).\n" + text);
  return path;
}

// The launched processes, watched until the world ends the run: anything
// else ending first is a failure, and so is a process that will not stop.
class Supervisor {
 public:
  Supervisor(const LaunchOptions& o, LaunchResult* res) : o_(o), res_(res) {
    struct sigaction sa {};
    sa.sa_handler = OnInterrupt;
    sigemptyset(&sa.sa_mask);
    g_interrupted = 0;
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  ~Supervisor() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  void Start(const ProcessPlan& p) { children_.push_back(Spawn(p.name, p.argv, p.log)); }
  size_t size() const { return children_.size(); }

  void Watch() {
    while (true) {
      int status = 0;
      struct rusage ru {};
      const pid_t pid = wait4(-1, &status, WNOHANG, &ru);
      if (pid > 0) {
        Ended(pid, status, ru);
        continue;
      }
      bool any = false;
      for (auto& c : children_) any = any || c.running;
      if (!any) break;
      if (g_interrupted && !stopping_) {
        if (!o_.quiet) std::cerr << "launch: interrupted; stopping every process\n";
        Fail(130, "interrupted");
        StopAll();
      }
      if (std::chrono::steady_clock::now() > deadline_) KillStragglers();
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    for (auto& c : children_) res_->processes.push_back(c.out);
  }

 private:
  void Fail(int code, const std::string& why) {
    if (res_->exit_code != 0) return;
    res_->exit_code = code;
    res_->error = why;
  }
  void StopAll() {
    for (auto& c : children_)
      if (c.running) kill(c.out.pid, SIGINT);
    stopping_ = true;
    deadline_ = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  }
  void KillStragglers() {
    for (auto& c : children_)
      if (c.running) {
        kill(c.out.pid, SIGKILL);
        c.out.killed = true;
        Fail(1, c.out.name + " did not stop within 5 s of SIGINT and was killed");
      }
    deadline_ = std::chrono::steady_clock::time_point::max();
  }
  void Ended(pid_t pid, int status, const struct rusage& ru) {
    for (auto& c : children_) {
      if (c.out.pid != pid) continue;
      c.running = false;
      c.out.status = Decode(status);
      c.out.cpu_seconds = static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
                          static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) / 1e6;
      c.out.max_rss_mb = static_cast<double>(ru.ru_maxrss) / 1024.0;
      const std::string where = c.out.log.empty() ? "the terminal" : c.out.log;
      if (!stopping_) {
        // Quitting the keyboard console ('q') ends the run; it is not a failure.
        const bool console_quit = o_.keyboard && c.out.name == "console" && c.out.status == 0;
        if (!console_quit && (c.out.name != "world" || c.out.status != 0))
          Fail(1, c.out.name + " (pid " + std::to_string(pid) + ") exited with status " + std::to_string(c.out.status) +
                      " before the run ended; see " + where);
        StopAll();
      } else if (c.out.status != 0 && !c.out.killed) {
        Fail(1, c.out.name + " exited with status " + std::to_string(c.out.status) + " at shutdown; see " + where);
      }
    }
  }

  const LaunchOptions& o_;
  LaunchResult* res_;
  std::vector<Child> children_;
  bool stopping_ = false;
  std::chrono::steady_clock::time_point deadline_ = std::chrono::steady_clock::time_point::max();
  struct sigaction old_int_ {}, old_term_ {};
};

}  // namespace

std::vector<ProcessPlan> PlanProcesses(const LaunchOptions& o, int robots, int per_process, int domain,
                                       const std::string& bin, const std::string& scenario_path,
                                       const std::string& report_path) {
  auto dds_args = [&](const std::string& which) {
    std::vector<std::string> a;
    const std::string& d = which.empty() ? o.dds : which;
    if (!d.empty()) a.insert(a.end(), {"--dds", d});
    if (!o.fast_transport.empty()) a.insert(a.end(), {"--fastdds-transport", o.fast_transport});
    if (!o.security.empty()) a.insert(a.end(), {"--security", fs::absolute(o.security).string()});
    a.insert(a.end(), {"--domain", std::to_string(domain)});
    if (o.rt_priority > 0) a.insert(a.end(), {"--rt-priority", std::to_string(o.rt_priority)});
    return a;
  };
  auto log = [&](const std::string& name) { return (fs::path(o.out_dir) / (name + ".log")).string(); };
  std::vector<ProcessPlan> plan;
  if (!o.record.empty()) {
    std::string topics;
    for (const auto& t : o.record_topics) topics += (topics.empty() ? "" : ",") + t;
    std::vector<std::string> rec = {bin + "/shoal", "record", "-o", fs::absolute(o.record).string(), "--force",
                                    "--topics", topics, "--note", "shoal launch " + scenario_path};
    for (auto& a : dds_args(o.dds)) rec.push_back(a);
    // Its enclave is the observer's (reads every topic), not the process name's.
    if (!o.security.empty()) rec.insert(rec.end(), {"--enclave", "observer"});
    plan.push_back({"recorder", rec, log("recorder")});
  }
  std::vector<std::string> world = {bin + "/shoal-world", "--scenario", scenario_path, "--report", report_path};
  if (!o.clock.empty()) world.insert(world.end(), {"--clock", o.clock});
  if (o.trace) world.insert(world.end(), {"--trace", (fs::path(o.out_dir) / "world.trace").string()});
  auto event_log = [&](std::vector<std::string>& args, const std::string& name) {
    if (o.event_logs) args.insert(args.end(), {"--event-log", (fs::path(o.out_dir) / "events" / (name + ".jsonl")).string()});
  };
  for (auto& a : dds_args(o.world_dds)) world.push_back(a);
  event_log(world, "world");
  plan.push_back({"world", world, log("world")});
  std::vector<std::string> console = {bin + "/shoal-console", "--scenario", scenario_path};
  if (!o.keyboard) console.push_back("--autopilot");
  if (!o.network.empty()) console.insert(console.end(), {"--network", fs::absolute(o.network).string()});
  event_log(console, "console");
  for (auto& a : dds_args(o.console_dds)) console.push_back(a);
  plan.push_back({"console", console, o.keyboard ? "" : log("console")});
  for (int w = 1; w <= o.farm_workers; ++w) {
    const std::string name = "farm-" + std::to_string(w);
    std::vector<std::string> farm = {bin + "/shoal-farm", "--worker", std::to_string(w), "--spool",
                                     (fs::path(o.out_dir) / name).string(), "--scenario", scenario_path};
    event_log(farm, name);
    for (auto& a : dds_args(o.dds)) farm.push_back(a);
    plan.push_back({name, farm, log(name)});
  }
  for (int first = 1; first < robots; first += per_process) {
    const int last = std::min(robots - 1, first + per_process - 1);
    const std::string ids = first == last ? std::to_string(first) : std::to_string(first) + "-" + std::to_string(last);
    std::vector<std::string> robot = {bin + "/shoal-robot", "--ids", ids, "--scenario", scenario_path,
                                      "--controller", o.robot_controller};
    if (o.save_memories) robot.insert(robot.end(), {"--save-memory", (fs::path(o.out_dir) / "memory-robot{id}.pb").string()});
    event_log(robot, "robot-" + ids);
    for (auto& a : dds_args(o.robot_dds)) robot.push_back(a);
    plan.push_back({"robot-" + ids, robot, log("robot-" + ids)});
  }
  return plan;
}

LaunchResult Launch(const LaunchOptions& o) {
  LaunchResult res;
  int robots = 0, per_process = 0, domain = 0;
  LaunchOptions with_keys = o;
  const std::string scenario_path = PrepareScenario(o, &robots, &per_process, &domain, &with_keys.security);
  res.report_path = (fs::path(o.out_dir) / "world.json").string();
  fs::remove(res.report_path);
  if (o.event_logs) fs::remove_all(fs::path(o.out_dir) / "events");  // one run's history, not a merge of runs
  const auto plan = PlanProcesses(with_keys, robots, per_process, domain, SelfDir(), scenario_path, res.report_path);
  // Each process takes the enclave of its own role; one exported for a
  // process run by hand would give them all one identity.
  unsetenv("SHOAL_ENCLAVE");
  const auto t0 = std::chrono::steady_clock::now();
  {
    Supervisor sup(o, &res);
    for (const ProcessPlan& p : plan) sup.Start(p);
    const size_t recorder = o.record.empty() ? 0 : 1;
    if (!o.quiet)
      std::cerr << "launch: " << (recorder ? "a recorder (" + o.record + "), " : "") << "world, console, "
                << o.farm_workers << " farm worker(s) and "
                << sup.size() - 2 - recorder - static_cast<size_t>(o.farm_workers) << " robot process(es) for "
                << robots << " robots; logs in " << o.out_dir << "/\n";
    sup.Watch();
  }
  res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  bool signalled = false;
  for (const auto& p : res.processes) signalled = signalled || p.status >= 128;
  // A participant that died by a signal leaves Fast DDS shared memory behind.
  if (signalled && std::system("fastdds shm clean > /dev/null 2>&1") != 0 && !o.quiet)
    std::cerr << "launch: 'fastdds shm clean' failed; leftover /dev/shm/fastrtps_* files may remain\n";
  if (std::ifstream in(res.report_path); in) {
    try {
      in >> res.world;
    } catch (const std::exception&) {
      res.world = nullptr;
    }
  }
  return res;
}

}  // namespace shoal::cli
