// shoal-world: the simulator service. See world_service.h.
#include "common/config/config.h"
#include "services/common/main_util.h"
#include "services/common/service.h"
#include "services/world/world_service.h"

int main(int argc, char** argv) {
  using namespace shoal;
  CLI::App app("The simulated world as a DDS participant: publishes sensor readings and poses, applies actions",
               "shoal-world");
  std::string scenario, clock, trace, report;
  bool quiet = false;
  service::DdsOptions dds;
  app.add_option("--scenario", scenario, "Scenario file (formation { } and distributed { }); default: the built-in demo");
  app.add_option("--clock", clock, "lockstep or real-time (default: the scenario's)")
      ->check(CLI::IsMember({"lockstep", "real-time"}));
  app.add_option("--trace", trace, "Write every robot's pose after every tick here (compare with shoal formation --trace)");
  app.add_option("--report", report, "Write the run's JSON summary here");
  app.add_flag("--quiet", quiet, "Log only errors");
  std::string event_log;
  service::AddEventLogOption(app, &event_log);
  std::vector<std::string> sets;
  service::AddSetOption(app, &sets);
  service::AddDdsOptions(app, &dds);
  return service::ServiceMain(app, argc, argv, [&] {
    config::LoadedScenario s = config::LoadScenario(scenario);
    for (const std::string& text : sets) config::ApplyOverrides(text, &s);
    const config::Source src = s.source->Nested(s.msg, "formation");
    const config::Source dsrc = s.source->Nested(s.msg, "distributed");
    const config::DistributedParams d = config::ToDistributedParams(s.msg.distributed(), dsrc);
    world::WorldOptions o;
    o.params = config::ToFormationParams(s.msg.formation(), src);
    o.leader = config::ToLeaderPlan(s.msg.formation(), src);
    o.lockstep = clock.empty() ? d.lockstep : clock == "lockstep";
    o.robot_timeout_s = d.robot_timeout_s;
    o.resend_s = d.resend_s;
    o.start_timeout_s = d.start_timeout_s;
    o.start_delay_s = d.start_delay_s;
    o.pose_every_ticks = d.pose_every_ticks;
    service::TakeScenarioDds(app.count("--domain") > 0, d.domain, d.security, d.security_where, &dds);
    o.trace_path = trace;
    o.report_path = report;
    o.event_log = event_log;
    o.quiet = quiet;
    if (!dds.security.empty()) o.rejoin_s = service::kSecureRejoinS;
    service::StopOnSignal stop;
    while (true) {
      auto participant = service::MakeParticipant(dds, "shoal-world");
      const int rc = world::WorldService(o, *participant).Run(stop.token());
      if (rc != service::kExitRejoin || stop.token().stop_requested()) return rc;
      // The start timeout counts from the first start, not from each rejoin.
      o.start_timeout_s -= o.rejoin_s;
      if (o.start_timeout_s <= o.rejoin_s) o.rejoin_s = 0;
    }
  });
}
