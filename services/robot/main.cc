// shoal-robot: one robot (or several) as a DDS participant. See robot_service.h.
#include <cmath>
#include <cstdio>

#include "services/main/scenario_flags.h"
#include "services/robot/robot_service.h"

namespace {
// A default as help shows it: "1.8", "0.02", "180".
std::string Text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}
// What the scenario says of a robot: its body, memory, controllers' settings,
// the anytime loop and the domain (unless --domain was given).
void FromScenario(const CLI::App& app, const std::string& scenario, shoal::service::CommonFlags* flags,
                  shoal::robot::RobotOptions* o, shoal::sim::SimParams* body, bool* batch) {
  using namespace shoal;
  const auto [s, d] = service::LoadServiceScenario(app, scenario, flags);
  const config::Source fsrc = s.source->Nested(s.msg, "formation");
  *body = config::ToFormationParams(s.msg.formation(), fsrc).sim;
  o->memory_length = d.memory_length;
  *batch = d.batch_hosted;
  o->world_timeout_s = d.world_timeout_s;
  o->settings = config::ToControllerSettings(s.msg.formation().controller(), fsrc.Nested(s.msg.formation(), "controller"));
  if (s.msg.formation().has_classic())
    o->settings.classic = config::ToClassicLogic(s.msg.formation().classic(), fsrc.Nested(s.msg.formation(), "classic"));
  o->seed = s.msg.formation().seed();
  o->anytime = config::ToDeliberatorParams(s.msg.anytime(), s.source->Nested(s.msg, "anytime"));
  o->graph = config::ToRobotGraphParams(s.msg.anytime(), s.source->Nested(s.msg, "anytime"));
  o->sim_base = config::ToTrainParams(s.msg.train(), s.source->Nested(s.msg, "train"));
}

// --id, --ids or --claim.
void TakeIds(const CLI::App& app, int id, const std::string& ids, const std::string& claim, shoal::robot::RobotOptions* o) {
  using namespace shoal;
  auto given = [&](const char* flag) { return app.count(flag) > 0; };
  if (!given("--id") && !given("--ids") && !given("--claim")) throw std::invalid_argument("give --id N, --ids LIST or --claim RANGE");
  if (given("--claim")) {
    o->claim = fleet::ParseClaimRange(claim);
    o->ids = {o->claim->first};  // replaced by the id the claim takes
  } else {
    o->ids = given("--id") ? std::vector<uint32_t>{static_cast<uint32_t>(id)} : service::ParseIds(ids);
  }
  for (uint32_t i : o->ids)
    if (i == 0) throw std::invalid_argument("ids = '" + ids + "': robot 0 is the leader, piloted by the console");
}

}  // namespace

int main(int argc, char** argv) {
  using namespace shoal;
  CLI::App app("A robot: hears its sensor topic, acts through its controller, takes pushed networks", "shoal-robot");
  std::string ids, scenario, controller = "none", outputs;
  int id = 1, history = 1;
  double top_speed = 0, turn_rate = 0, dt = 0, world_timeout = 0;
  int64_t memory_length = 0;
  bool quiet = false, no_batch = false;
  service::CommonFlags flags;
  auto* id_opt = app.add_option("--id", id, "This robot's id (1 and up; 0 is the leader, piloted by the console)")
                     ->check(CLI::Range(1, 1 << 30));
  auto* ids_opt = app.add_option("--ids", ids, "Host several robots in this process: 1-99, 1-4,7")->excludes(id_opt);
  std::string claim;
  app.add_option("--claim", claim,
                 "Take one free id from this range (1-10), agreed with the other claimants: for scaled containers. "
                 "With every id taken, stand by until one is free")
      ->excludes(id_opt)
      ->excludes(ids_opt);
  app.add_option("--scenario", scenario, "Take the body (formation.sim) and memory settings from this scenario");
  app.add_option("--controller", controller,
                 "Controller until a network arrives: none (stand still), classic, behavior, random, pattern or purposeful")
      ->check(CLI::IsMember({"none", "classic", "behavior", "random", "pattern", "purposeful"}));
  app.add_option("--history", history, "Accept only networks with this input history (default: the first one's)")
      ->check(CLI::PositiveNumber);
  app.add_option("--outputs", outputs, "Accept only networks with these outputs: continuous or wta")
      ->check(CLI::IsMember({"continuous", "wta"}));
  const sim::SimParams body_defaults;
  const robot::RobotOptions robot_defaults;
  app.add_option("--top-speed", top_speed, "m/s (default " + Text(body_defaults.top_speed) + ", or the scenario's)");
  app.add_option("--max-turn-rate-deg", turn_rate,
                 "deg/s (default " + Text(body_defaults.max_turn_rate * 180 / M_PI) + ", or the scenario's)");
  app.add_option("--dt", dt, "s per world tick (default " + Text(body_defaults.dt) + ", or the scenario's)");
  app.add_option("--memory-length", memory_length,
                 "Sensor/action pairs kept (default " + std::to_string(robot_defaults.memory_length) + ", or the scenario's)");
  app.add_option("--world-timeout", world_timeout,
                 "Stop when no reading arrives for this many s (default " + Text(robot_defaults.world_timeout_s) +
                     ", or the scenario's)");
  app.add_flag("--quiet", quiet, "Log only errors and refusals");
  app.add_flag("--no-batch", no_batch,
               "Several robots here: take their readings and send their actions one sample per robot, not one batch "
               "per tick (the scenario's distributed { batch_hosted })");
  std::string memory_out;
  app.add_option("--save-memory", memory_out,
                 "On shutdown write each robot's recent memory to this file ({id} = the robot's id)");
  service::AddCommonFlags(app, &flags);
  return service::ServiceMain(app, argc, argv, [&] {
    robot::RobotOptions o;
    auto given = [&](const char* flag) { return app.count(flag) > 0; };
    TakeIds(app, id, ids, claim, &o);
    sim::SimParams body;
    bool batch = config::DistributedParams{}.batch_hosted;
    // No scenario: the built-in demo's body, and the domain of the flags alone.
    if (!scenario.empty() || !flags.sets.empty()) FromScenario(app, scenario, &flags, &o, &body, &batch);
    if (given("--top-speed")) body.top_speed = top_speed;
    if (given("--max-turn-rate-deg")) body.max_turn_rate = turn_rate * M_PI / 180;
    if (given("--dt")) body.dt = dt;
    if (given("--memory-length")) {
      if (memory_length < 1)
        throw std::invalid_argument("--memory-length " + std::to_string(memory_length) + ": expected at least 1 pair");
      o.memory_length = static_cast<size_t>(memory_length);
    }
    if (given("--world-timeout")) {
      if (!(world_timeout > 0))
        throw std::invalid_argument("--world-timeout " + Text(world_timeout) + ": expected > 0 s");
      o.world_timeout_s = world_timeout;
    }
    body.Validate();
    o.body = control::BodyLimits::From(body);
    o.dt = body.dt;
    o.initial = controller;
    if (given("--history")) o.history = history;
    if (!outputs.empty()) o.output_kind = outputs == "wta" ? nn::OutputKind::kWinnerTakeAll : nn::OutputKind::kContinuous;
    o.quiet = quiet;
    o.batch = batch && !no_batch && o.ids.size() > 1;
    o.event_log = flags.event_log;
    o.memory_out = memory_out;
    o.scenario = scenario.empty() ? "(no scenario)" : scenario;
    if (!flags.dds.security.empty()) o.rejoin_s = service::kSecureRejoinS;
    o.held = std::make_shared<robot::RobotOptions::HeldClaim>();  // across the participants of the loop below
    service::StopOnSignal stop;
    const std::string name = o.claim ? "shoal-robot-claimant" : "shoal-robot-" + std::to_string(o.ids.front());
    while (true) {
      auto participant = service::MakeParticipant(flags.dds, name);
      const int rc = robot::RobotService(o, *participant).Run(stop.token());
      if (rc != service::kExitRejoin || stop.token().stop_requested()) return rc;
    }
  });
}
