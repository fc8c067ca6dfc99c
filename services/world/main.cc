// shoal-world: the simulator service. See world_service.h.
#include "common/config/config.h"
#include "services/main/scenario_flags.h"
#include "services/world/world_service.h"

int main(int argc, char** argv) {
  using namespace shoal;
  CLI::App app("The simulated world as a DDS participant: publishes sensor readings and poses, applies actions",
               "shoal-world");
  std::string scenario, clock, trace, report;
  bool quiet = false;
  service::CommonFlags flags;
  app.add_option("--scenario", scenario, "Scenario file (formation { } and distributed { }); default: the built-in demo");
  app.add_option("--clock", clock, "lockstep or real-time (default: the scenario's)")
      ->check(CLI::IsMember({"lockstep", "real-time"}));
  app.add_option("--trace", trace, "Write every robot's pose after every tick here (compare with shoal formation --trace)");
  app.add_option("--report", report, "Write the run's JSON summary here");
  app.add_flag("--quiet", quiet, "Log only errors");
  service::AddCommonFlags(app, &flags);
  return service::ServiceMain(app, argc, argv, [&] {
    const auto [s, d] = service::LoadServiceScenario(app, scenario, &flags);
    const config::Source src = s.source->Nested(s.msg, "formation");
    world::WorldOptions o;
    o.params = config::ToFormationParams(s.msg.formation(), src);
    o.leader = config::ToLeaderPlan(s.msg.formation(), src);
    o.lockstep = clock.empty() ? d.lockstep : clock == "lockstep";
    o.robot_timeout_s = d.robot_timeout_s;
    o.resend_s = d.resend_s;
    o.start_timeout_s = d.start_timeout_s;
    o.start_delay_s = d.start_delay_s;
    o.pose_every_ticks = d.pose_every_ticks;
    o.trace_path = trace;
    o.report_path = report;
    o.event_log = flags.event_log;
    o.quiet = quiet;
    if (!flags.dds.security.empty()) o.rejoin_s = service::kSecureRejoinS;
    service::StopOnSignal stop;
    while (true) {
      auto participant = service::MakeParticipant(flags.dds, "shoal-world");
      const int rc = world::WorldService(o, *participant).Run(stop.token());
      if (rc != service::kExitRejoin || stop.token().stop_requested()) return rc;
      // The start timeout counts from the first start, not from each rejoin.
      o.start_timeout_s -= o.rejoin_s;
      if (o.start_timeout_s <= o.rejoin_s) o.rejoin_s = 0;
    }
  });
}
