// shoal launch: the formation as separate DDS processes (see launch.h).
#include <iostream>

#include "services/record/topic_list.h"
#include "tools/shoal/commands.h"
#include "tools/shoal/launch.h"
#include "tools/shoal/report.h"

namespace shoal::cli {

void PrintLaunchSummary(const LaunchResult& r) {
  const auto& w = r.world;
  if (w.is_object()) {
    const auto& lat = w["latency_us"];
    std::vector<std::vector<std::string>> rows = {
        {"clock", "ticks", "sim [s]", "wall [s]", "ticks/s", "mean d [m]", "max d [m]", "lost-leader", "late", "missing",
         "refused", "resends", "latency p50/p99/max [us]"},
        {w["clock"], std::to_string(w["ticks"].get<uint64_t>()), Fixed(w["simulated_seconds"], 1),
         Fixed(w["wall_seconds"], 2), Fixed(w["ticks_per_second"], 0), Fixed(w["mean_distance_m"], 2),
         Fixed(w["max_distance_m"], 2), std::to_string(w["lost_leader_events"].get<int>()),
         std::to_string(w["late_actions"].get<uint64_t>()), std::to_string(w["missing_actions"].get<uint64_t>()),
         std::to_string(w["refused_actions"].get<uint64_t>()), std::to_string(w["resends"].get<uint64_t>()),
         Fixed(lat["p50"], 0) + "/" + Fixed(lat["p99"], 0) + "/" + Fixed(lat["max"], 0)}};
    PrintTable(rows);
  }
  for (const auto& p : r.processes)
    if (p.status != 0) std::cout << "  " << p.name << ": exit status " << p.status << (p.killed ? " (killed)" : "") << ", log " << p.log << "\n";
  if (r.exit_code != 0) std::cout << "launch failed: " << r.error << "\n";
}

// Which processes, their DDS and their security.
void AddProcessOptions(CLI::App* cmd, LaunchOptions* o) {
  cmd->add_option("--config,--scenario", o->scenario, "Scenario file; default: the built-in demo scenario");
  cmd->add_option("--network", o->network, "Follower network the console pushes to every robot (v1)");
  cmd->add_option("--clock", o->clock, "lockstep or real-time (default: the scenario's distributed.clock)")
      ->check(CLI::IsMember({"lockstep", "real-time"}));
  cmd->add_option("--set", o->overrides, "Scenario fields to override, text format: 'formation { robots: 5 }' (again: merged over the last)")
      ->expected(1)
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  cmd->add_option("--dds", o->dds, "fastdds or cyclonedds for every process (default: $SHOAL_DDS, else the build's)");
  cmd->add_option("--world-dds", o->world_dds, "DDS of the world process only");
  cmd->add_option("--console-dds", o->console_dds, "DDS of the console process only");
  cmd->add_option("--robot-dds", o->robot_dds, "DDS of the robot processes only");
  cmd->add_option("--fastdds-transport", o->fast_transport, "udp (default), shm or builtin");
  cmd->add_option("--security", o->security,
                  "DDS-Security keystore (tools/make-certs): every process authenticates with its own enclave "
                  "(world, console, robot-N, farm-N) and may publish only what its permissions grant (default: the scenario's "
                  "distributed.security)")
      ->envname("SHOAL_SECURITY");
}

// What the robots run and what the launch keeps of the session.
void AddSessionOptions(CLI::App* cmd, LaunchOptions* o) {
  cmd->add_option("--robot-controller", o->robot_controller,
                  "What robots run before a network arrives: none, classic, behavior, random, pattern or purposeful")
      ->check(CLI::IsMember({"none", "classic", "behavior", "random", "pattern", "purposeful"}));
  cmd->add_flag("--save-memories", o->save_memories, "Robots write OUT/memory-robot{id}.pb (their recent memory) on shutdown");
  cmd->add_flag("--event-logs", o->event_logs,
                "Console, farm workers and robots append what they do to OUT/events/ (check: shoal history check OUT/events)");
  cmd->add_option("--robots-per-process", o->robots_per_process, "Robots hosted by each robot process");
  cmd->add_option("--farm", o->farm_workers,
                  "Start this many learning farm workers (shoal-farm; spools in OUT/farm-N); robots ask them when "
                  "anytime { enabled: true }")
      ->check(CLI::Range(0, 64));
  cmd->add_option("--domain", o->domain, "DDS domain id (default: the scenario's)");
  cmd->add_option("--rt-priority", o->rt_priority, "Every process under SCHED_FIFO at this priority (needs root)");
  cmd->add_flag("--trace", o->trace, "The world writes every pose of every tick to OUT/world.trace");
  cmd->add_option("--record", o->record,
                  "Record the session to this file (shoal record; replay it with shoal replay); the world then waits "
                  "distributed.start_delay_s (1 s unless set) before tick 0");
  cmd->add_option("--record-topics", o->record_topics, "Topics to record: sensor, action, ... or all")
      ->capture_default_str()
      ->delimiter(',');
  cmd->add_flag("--keyboard", o->keyboard, "Pilot the leader from this terminal instead of the autopilot");
  cmd->add_option("-o,--out", o->out_dir, "Folder for logs, the scenario used and world.json");
}

int RunLaunch(const LaunchOptions& o, bool json, const std::set<std::string>& given) {
  // The defaults mean "the scenario's"; given, a value must be one.
  if (given.count("--domain") && o.domain < 0)
    throw std::invalid_argument("--domain " + std::to_string(o.domain) + ": expected a DDS domain id >= 0");
  if (given.count("--robots-per-process") && o.robots_per_process < 1)
    throw std::invalid_argument("--robots-per-process " + std::to_string(o.robots_per_process) + ": expected >= 1");
  if (!o.record.empty()) record::ResolveTopics(o.record_topics, "--record-topics");  // a bad name now, not in the recorder's log
  const LaunchResult r = Launch(o);
  if (json) {
    std::cout << r.world.dump(1) << "\n";
  } else {
    PrintLaunchSummary(r);
    std::cout << "report: " << r.report_path << "; logs: " << o.out_dir << "/*.log\n";
  }
  return r.exit_code;
}

void AddLaunch(CLI::App& app, RunFn* run) {
  auto* cmd = app.add_subcommand("launch", "Run the formation as separate DDS processes: world, console and robots");
  auto o = std::make_shared<LaunchOptions>();
  auto json = std::make_shared<bool>(false);
  AddProcessOptions(cmd, o.get());
  AddSessionOptions(cmd, o.get());
  cmd->add_flag("--json", *json, "Print the world's JSON summary");
  cmd->callback([o, json, run, cmd] {
    const std::set<std::string> given = GivenOptions(*cmd);
    *run = [o, json, given] { return RunLaunch(*o, *json, given); };
  });
}

}  // namespace shoal::cli
