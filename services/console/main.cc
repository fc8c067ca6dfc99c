// shoal-console: the leader console. See console_service.h.
#include <unistd.h>

#include "common/config/config.h"
#include "services/main/scenario_flags.h"
#include "services/console/console_service.h"

int main(int argc, char** argv) {
  using namespace shoal;
  CLI::App app("The leader console: pilots robot 0, assigns the formation, pushes a first network, shows status",
               "shoal-console");
  std::string scenario, network;
  bool autopilot = false, exit_when_finished = false, quiet = false;
  service::CommonFlags flags;
  app.add_option("--scenario", scenario, "Scenario file (its formation { } section); default: the built-in demo");
  app.add_flag("--autopilot", autopilot, "Drive the leader along the scenario's course (or random autopilot), headless");
  app.add_option("--network", network, "Push this network (.pb, .txtpb or the dissertation's text format) to every follower as v1");
  app.add_flag("--exit-when-finished", exit_when_finished, "Exit when the world says the scenario is over");
  app.add_flag("--quiet", quiet, "Log only errors");
  service::AddCommonFlags(app, &flags);
  return service::ServiceMain(app, argc, argv, [&] {
    const config::LoadedScenario s = service::LoadServiceScenario(app, scenario, &flags).s;
    const config::Source src = s.source->Nested(s.msg, "formation");
    console::ConsoleOptions o;
    o.params = config::ToFormationParams(s.msg.formation(), src);
    o.leader = config::ToLeaderPlan(s.msg.formation(), src);
    try {
      o.bands = acoustics::PlanBands(o.params.robots, config::ToBandPlan(s.msg.formation()));
    } catch (const std::invalid_argument& e) {
      if (!quiet) service::Log("console", std::string("no band plan published: ") + e.what());
    }
    o.keyboard = !autopilot;
    if (o.keyboard && !isatty(STDIN_FILENO))
      throw std::invalid_argument("no terminal for the keyboard console: run it in a terminal or pass --autopilot");
    if (!network.empty()) o.network = std::make_shared<const nn::NetworkRecord>(nn::LoadNetwork(network));
    o.exit_when_finished = exit_when_finished;
    o.quiet = quiet;
    o.event_log = flags.event_log;
    service::StopOnSignal stop;
    auto participant = service::MakeParticipant(flags.dds, "shoal-console");
    return console::ConsoleService(o, *participant).Run(stop.token());
  });
}
