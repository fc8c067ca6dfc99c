// shoal-farm: one learning farm worker. See farm_service.h.
#include "services/main/scenario_flags.h"
#include "services/farm/farm_service.h"

int main(int argc, char** argv) {
  using namespace shoal;
  CLI::App app("A learning farm worker: spools robots' memories, learns controllers offboard, pushes them back",
               "shoal-farm");
  farm::FarmOptions o;
  std::string scenario;
  service::CommonFlags flags;
  app.add_option("--worker", o.worker_id, "This worker's id, unique in the farm (ownership of requests is by id)")
      ->capture_default_str()
      ->check(CLI::Range(1u, 1000000u));
  app.add_option("--spool", o.spool, "This worker's own spool folder (default: farm-spool/worker-ID)");
  app.add_option("--scenario", scenario, "Scenario file: its distributed { domain } and train { } (ga-sim's chapter-3 training); default: the built-in demo");
  app.add_option("--threads", o.threads, "GA fitness threads (0 = all cores; the result does not depend on it)")
      ->capture_default_str()
      ->check(CLI::Range(0, 256));
  app.add_option("--max-pairs", o.limits.max_pairs, "Refuse memories of more pairs than this")
      ->capture_default_str()
      ->check(CLI::Range(uint64_t{1}, uint64_t{100'000'000}));
  app.add_option("--deadline", o.deadline_s, "A worker not heard for this long (s) is gone; its requests move")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 600.0));
  app.add_option("--startup", o.startup_s, "Listen this long (s) for the other workers before running jobs")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 600.0));
  app.add_option("--memory-wait", o.memory_wait_s, "A request whose memory has not arrived after this long (s) fails")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 3600.0));
  app.add_option("--max-queued-per-robot", o.max_queued_per_robot, "More queued requests from one robot are refused")
      ->capture_default_str()
      ->check(CLI::Range(1u, 10000u));
  app.add_flag("--quiet", o.quiet, "Log only errors");
  service::AddCommonFlags(app, &flags);
  return service::ServiceMain(app, argc, argv, [&] {
    if (o.spool.empty()) o.spool = "farm-spool/worker-" + std::to_string(o.worker_id);
    // The built-in demo when no scenario is given: its train { } is ga-sim's.
    const config::LoadedScenario s = service::LoadServiceScenario(app, scenario, &flags).s;
    o.event_log = flags.event_log;
    o.sim_base = config::ToTrainParams(s.msg.train(), s.source->Nested(s.msg, "train"));
    service::StopOnSignal stop;
    auto participant = service::MakeParticipant(flags.dds, "shoal-farm-" + std::to_string(o.worker_id));
    return farm::FarmService(o, *participant).Run(stop.token());
  });
}
