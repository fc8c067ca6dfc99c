// The simulator as a DDS participant (services/README.md): owns a
// sim::World, publishes every follower's sensor reading and every robot's
// pose each tick, applies the actions robots send back and the console's
// leader commands.
//
// Clocks:
//  - lockstep: tick k is stepped once every live robot has answered tick k's
//    reading (and the console has piloted the leader for tick k). Readings
//    are computed once per tick and re-sent, unchanged, to robots that have
//    not answered after `resend_s`, so a lost best-effort sample costs time,
//    never determinism. A lockstep run reproduces RunFormation's poses bit for
//    bit for the same scenario and seed.
//  - real time: a tick every dt of wall time; a robot whose action for tick k
//    has not arrived by tick k+1 keeps its previous action (counted late).
// A robot whose status heartbeat stops for `robot_timeout_s` is gone: it gets
// a stop action (counted missing) until it reports ready again.
#pragma once

#include <cstdint>
#include <stop_token>
#include <string>

#include "common/formation/formation.h"
#include "common/sim/autopilot.h"
#include "common/transport/transport.h"
#include "services/common/service.h"

namespace shoal::world {

struct WorldOptions {
  formation::FormationParams params;
  sim::LeaderPlan leader;   // only its start pose is used
  bool lockstep = true;
  double robot_timeout_s = 1.0;
  double resend_s = 0.2;
  double start_timeout_s = 60.0;
  double start_delay_s = 0;  // after every robot is ready, before tick 0
  // > 0: a world that has heard no console or no robot for this long while
  // it waits to start returns service::kExitRejoin (set with DDS-Security:
  // a world whose inbound Fast DDS never set up).
  double rejoin_s = 0;
  uint32_t world_id = 0;
  uint32_t pose_every_ticks = 5;  // followers' poses; the console pilots from the leader's, sent every tick
  std::string trace_path;      // poses after every tick (formation::AppendTrace)
  std::string report_path;     // JSON summary
  std::string event_log;       // the world's part of the fleet's history (common/fleet/history.h); empty: none
  bool quiet = false;
};

// Run: Returns the process exit status: 0 when the scenario ran to its end, 2 if
// robots never became ready, 3 if stopped before the end. Throws
// std::invalid_argument for options that do not describe a formation.
using WorldService = service::Service<WorldOptions>;

}  // namespace shoal::world

namespace shoal::service {

template <>
int Service<world::WorldOptions>::Run(std::stop_token stop);

}  // namespace shoal::service
