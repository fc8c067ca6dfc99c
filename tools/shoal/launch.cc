#include "tools/shoal/launch.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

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

LaunchResult Launch(const LaunchOptions& o) {
  LaunchResult res;
  config::LoadedScenario s = config::LoadScenario(o.scenario);
  config::ApplyOverrides(o.overrides, &s);
  // Checks the whole scenario here, so a bad file fails before anything starts.
  const config::Source fsrc = s.source->Nested(s.msg, "formation");
  const auto params = config::ToFormationParams(s.msg.formation(), fsrc);
  (void)config::ToLeaderPlan(s.msg.formation(), fsrc);
  auto& f = *s.msg.mutable_formation();
  if (f.leader_case() == proto::FormationConfig::kCourse && !config::IsCourseName(f.course()))
    f.set_course(fs::absolute(fs::path(s.source->dir()) / f.course()).lexically_normal().string());
  if (o.domain >= 0) s.msg.mutable_distributed()->set_domain(o.domain);
  if (o.robots_per_process > 0) s.msg.mutable_distributed()->set_robots_per_process(o.robots_per_process);
  const int per_process = s.msg.distributed().robots_per_process();
  if (per_process < 1)
    throw std::invalid_argument("robots_per_process = " + std::to_string(per_process) + ": expected >= 1");

  fs::create_directories(o.out_dir);
  const std::string scenario_path = (fs::path(o.out_dir) / "scenario.txtpb").string();
  std::string text;
  google::protobuf::TextFormat::PrintToString(s.msg, &text);
  WriteFileAtomic(scenario_path, "# The scenario this run used (written by shoal launch).\n" + text);
  res.report_path = (fs::path(o.out_dir) / "world.json").string();
  fs::remove(res.report_path);

  const std::string bin = SelfDir();
  auto dds_args = [&](const std::string& which) {
    std::vector<std::string> a;
    const std::string& d = which.empty() ? o.dds : which;
    if (!d.empty()) a.insert(a.end(), {"--dds", d});
    if (!o.fast_transport.empty()) a.insert(a.end(), {"--fastdds-transport", o.fast_transport});
    a.insert(a.end(), {"--domain", std::to_string(s.msg.distributed().domain())});
    if (o.rt_priority > 0) a.insert(a.end(), {"--rt-priority", std::to_string(o.rt_priority)});
    return a;
  };
  auto log = [&](const std::string& name) { return (fs::path(o.out_dir) / (name + ".log")).string(); };

  std::vector<Child> children;
  struct sigaction sa {}, old_int {}, old_term {};
  sa.sa_handler = OnInterrupt;
  sigemptyset(&sa.sa_mask);
  g_interrupted = 0;
  sigaction(SIGINT, &sa, &old_int);
  sigaction(SIGTERM, &sa, &old_term);
  const auto t0 = std::chrono::steady_clock::now();

  std::vector<std::string> world = {bin + "/shoal-world", "--scenario", scenario_path, "--report", res.report_path};
  if (!o.clock.empty()) world.insert(world.end(), {"--clock", o.clock});
  if (o.trace) world.insert(world.end(), {"--trace", (fs::path(o.out_dir) / "world.trace").string()});
  for (auto& a : dds_args(o.world_dds)) world.push_back(a);
  children.push_back(Spawn("world", world, log("world")));

  std::vector<std::string> console = {bin + "/shoal-console", "--scenario", scenario_path};
  if (!o.keyboard) console.push_back("--autopilot");
  if (!o.network.empty()) console.insert(console.end(), {"--network", fs::absolute(o.network).string()});
  for (auto& a : dds_args(o.console_dds)) console.push_back(a);
  children.push_back(Spawn("console", console, o.keyboard ? "" : log("console")));

  for (int first = 1; first < params.robots; first += per_process) {
    const int last = std::min(params.robots - 1, first + per_process - 1);
    const std::string ids = first == last ? std::to_string(first) : std::to_string(first) + "-" + std::to_string(last);
    std::vector<std::string> robot = {bin + "/shoal-robot", "--ids", ids, "--scenario", scenario_path,
                                      "--controller", o.robot_controller};
    if (o.save_memories) {
      robot.push_back("--save-memory");
      robot.push_back((std::filesystem::path(o.out_dir) / "memory-robot{id}.pb").string());
    }
    for (auto& a : dds_args(o.robot_dds)) robot.push_back(a);
    const std::string name = "robot-" + ids;
    children.push_back(Spawn(name, robot, log(name)));
  }
  if (!o.quiet)
    std::cerr << "launch: world, console and " << children.size() - 2 << " robot process(es) for " << params.robots
              << " robots; logs in " << o.out_dir << "/\n";

  // Watch: the world ending ends the run; anything else ending first is a failure.
  bool stopping = false;
  auto stop_all = [&] {
    for (auto& c : children)
      if (c.running) kill(c.out.pid, SIGINT);
    stopping = true;
  };
  auto stop_deadline = std::chrono::steady_clock::time_point::max();
  while (true) {
    int status = 0;
    struct rusage ru {};
    const pid_t pid = wait4(-1, &status, WNOHANG, &ru);
    if (pid > 0) {
      for (auto& c : children) {
        if (c.out.pid != pid) continue;
        c.running = false;
        c.out.status = Decode(status);
        c.out.cpu_seconds = static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
                            static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) / 1e6;
        c.out.max_rss_mb = static_cast<double>(ru.ru_maxrss) / 1024.0;
        if (!stopping) {
          // Quitting the keyboard console ('q') ends the run; it is not a failure.
          const bool console_quit = o.keyboard && c.out.name == "console" && c.out.status == 0;
          if (!console_quit && (c.out.name != "world" || c.out.status != 0)) {
            res.exit_code = 1;
            res.error = c.out.name + " (pid " + std::to_string(pid) + ") exited with status " +
                        std::to_string(c.out.status) + " before the run ended; see " +
                        (c.out.log.empty() ? "the terminal" : c.out.log);
          }
          stop_all();
          stop_deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
        } else if (c.out.status != 0 && res.exit_code == 0 && !c.out.killed) {
          res.exit_code = 1;
          res.error = c.out.name + " exited with status " + std::to_string(c.out.status) + " at shutdown; see " +
                      (c.out.log.empty() ? "the terminal" : c.out.log);
        }
      }
      continue;
    }
    bool any = false;
    for (auto& c : children) any = any || c.running;
    if (!any) break;
    if (g_interrupted && !stopping) {
      if (!o.quiet) std::cerr << "launch: interrupted; stopping every process\n";
      res.exit_code = 130;
      res.error = "interrupted";
      stop_all();
      stop_deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    }
    if (std::chrono::steady_clock::now() > stop_deadline) {
      for (auto& c : children)
        if (c.running) {
          kill(c.out.pid, SIGKILL);
          c.out.killed = true;
          if (res.exit_code == 0) {
            res.exit_code = 1;
            res.error = c.out.name + " did not stop within 5 s of SIGINT and was killed";
          }
        }
      stop_deadline = std::chrono::steady_clock::time_point::max();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
  res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  bool signalled = false;
  for (auto& c : children) {
    res.processes.push_back(c.out);
    signalled = signalled || c.out.status >= 128;
  }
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
