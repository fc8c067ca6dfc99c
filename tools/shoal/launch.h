// Starts a distributed run from one scenario: the world, the console and the
// robot processes (each a separate DDS participant), one log per process,
// and shuts them all down when the world says the scenario is over, on
// Ctrl-C, or when a process fails. Used by `shoal launch` and `shoal demo`.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace shoal::cli {

struct LaunchOptions {
  std::string scenario;       // file; empty: the built-in demo scenario
  std::vector<std::string> overrides;  // text format of a Scenario each, merged over the file in order
  std::string network;        // pushed by the console to every follower
  std::string out_dir = "reports/launch";
  std::string clock;          // "", "lockstep" or "real-time"
  std::string dds;            // every process, unless one of the next three says otherwise
  std::string world_dds, console_dds, robot_dds;
  std::string fast_transport;
  std::string security;       // DDS-Security keystore for every process (each its own enclave)
  std::string robot_controller = "none";  // before a network arrives: none, classic, behavior, an explorer
  bool save_memories = false;  // robots write OUT/memory-robot{id}.pb on shutdown
  bool event_logs = false;     // console, farm workers and robots append to OUT/events/NAME.jsonl (the fleet's history)
  int farm_workers = 0;        // learning farm workers (shoal-farm), spools in OUT/farm-N
  int robots_per_process = 0;  // 0: the scenario's
  int domain = -1;             // -1: the scenario's
  int rt_priority = 0;         // > 0: every process under SCHED_FIFO
  bool trace = false;          // the world writes OUT/world.trace
  // Set: `shoal record` takes these topics to this file from before the
  // world starts (which waits distributed.start_delay_s, 1 s unless set, for
  // it to match) until the run ends.
  std::string record;
  std::vector<std::string> record_topics{"all"};
  bool keyboard = false;       // the console runs in this terminal
  bool quiet = false;
};

struct ProcessOutcome {
  std::string name, log;
  int pid = 0;
  int status = 0;              // exit status, or 128 + signal
  bool killed = false;         // had to be SIGKILLed at shutdown
  double cpu_seconds = 0;      // user + system
  double max_rss_mb = 0;       // peak resident memory
};

struct LaunchResult {
  int exit_code = 0;           // 0: every process ended well
  std::string error;           // why not, one line
  std::string report_path;     // OUT/world.json
  nlohmann::json world;        // its content, if written
  std::vector<ProcessOutcome> processes;
  double wall_seconds = 0;
};

// One process of the run: its name, command line and log ("" = the terminal).
struct ProcessPlan {
  std::string name;
  std::vector<std::string> argv;
  std::string log;
};
// The processes a run starts: the recorder (if any), the world, then the console, the farm's
// workers, then the robots `robots_per_process` at a time (ids 1 .. robots - 1; 0 is the
// leader, which the console pilots). `bin` holds the service binaries;
// `scenario_path` is the scenario as written for the run.
std::vector<ProcessPlan> PlanProcesses(const LaunchOptions& o, int robots, int robots_per_process, int domain,
                                       const std::string& bin, const std::string& scenario_path,
                                       const std::string& report_path);

LaunchResult Launch(const LaunchOptions& options);
// The world's figures as a table, and which processes failed.
void PrintLaunchSummary(const LaunchResult& r);

}  // namespace shoal::cli
