// One robot (or several, for scale runs) as a DDS participant. Per robot,
// three layers:
//  - control: the active controller turns each sensor reading into an
//    action (plus the tree's sibling repulsion), on the middleware's thread
//    as the reading arrives;
//  - sequencer: a pushed controller is swapped in when it fits the robot
//    (at the tick it names, in lockstep) and refused with a logged reason
//    when it does not;
//  - deliberator (common/anytime): the punctuated anytime loop. It notices
//    goal failure from the robot's own ears, records, uploads the memory and
//    asks the farm (re-sending until a worker acknowledges), learns onboard
//    when no answer comes, runs each new controller on probation and keeps
//    it or rolls back. Every transition is logged and in the status, which
//    goes out a few times a second. Beside it, when enabled, the graph
//    observer (common/observer/on_robot.h): built from the robot's own
//    memory, it reports where the robot is in its experience and how much
//    the world departs from it; a surprise is noticed as a goal failure is.
// A robot knows nothing but its sensor topic: the world's simulated readings
// and the audio driver's real ones look the same to it. It records a recent
// memory of what it sensed and did.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <stop_token>
#include <string>
#include <vector>

#include "common/anytime/deliberator.h"
#include "common/control/controller.h"
#include "common/control/make_controller.h"
#include "common/nn/network.h"
#include "common/observer/on_robot.h"
#include "common/fleet/claim.h"
#include "common/train/sim_task.h"
#include "common/transport/transport.h"
#include "services/common/service.h"

namespace shoal::robot {

struct RobotOptions {
  std::vector<uint32_t> ids;
  // Take one free id from this range instead (common/fleet/claim.h): for
  // containers scaled by docker-compose, which have no index. `ids` is then
  // ignored.
  std::optional<fleet::ClaimRange> claim;
  // Set by the process that runs the service again on a new participant
  // after a rejoin: the id a claim took and the instance that took it, so
  // that the robot joins again as itself instead of claiming a second time.
  // Null: a claimed robot never asks to join again.
  struct HeldClaim {
    uint32_t id = 0;
    std::string instance;
  };
  std::shared_ptr<HeldClaim> held;
  // Several robots in this process: take their readings and send their
  // actions as one sample per tick each way (shoal/sensor_batch and
  // shoal/action_batch, keyed by the lowest id), which costs the process and
  // the world a DDS sample per tick instead of one per robot. Readings sent
  // one by one (the audio driver's, a world that does not batch) are still
  // answered one by one.
  bool batch = false;
  control::BodyLimits body{1.8, 3.14159265358979323846 * 0.02};
  // Controller before a network arrives: none (stand still), or classic,
  // behavior, random, pattern, purposeful (control/make_controller.h).
  std::string initial = "none";
  // > 0: before its first reading, a robot that has heard no world clock, or
  // has no assignment and controller, for this long returns
  // service::kExitRejoin (set with DDS-Security). A world or console that is
  // not up yet costs a new participant every period, nothing else.
  double rejoin_s = 0;
  control::ControllerSettings settings;
  uint64_t seed = 1;  // explorers' random choices
  std::string memory_out;  // save each robot's recent memory here on shutdown ("{id}" = its id)
  std::string scenario;    // named in saved memories
  // Pin the interface a network must have; unset (-1 / empty): the first
  // accepted network sets it and later ones must match.
  int history = -1;
  std::optional<nn::OutputKind> output_kind;
  size_t memory_length = 3000;
  double dt = 0.02;  // s per tick, for the memory's clock
  double world_timeout_s = 1.0;
  double claim_wait_s = 1.5;  // listen this long for another process with the same id
  double status_period_s = 0.25;
  // A batched host's statuses per second, at most (its robots' period grows
  // to robots / cap; the world and the console take any of the host's
  // statuses as all its robots' heartbeat). 1 000 robots at 4 Hz each are
  // 4 000 reliable samples a second to every reader: measured on 2 cores,
  // 10 hosts of 100 robots never started a real-time run at 4 Hz, were 13 %
  // late at a cap of 200 and 0.02 % at 50. A host of 1 000 thus reports each
  // robot every 20 s, and a second process for one of its ids may take that
  // long to be told the id is taken. Periodic statuses only: a notable
  // change (status_due) is reported at once.
  double status_rate_cap = 50;
  anytime::DeliberatorParams anytime;  // off by default: the robot only watches
  observer::RobotGraphParams graph;    // the graph observer (anytime { graph { } }); off by default
  train::TrainParams sim_base;         // onboard ga-sim's chapter-3 training (the scenario's train { })
  bool quiet = false;
  std::string event_log;  // append what this process does here (common/fleet/history.h); empty: nothing
};

// Run: Exit status: 0 when stopped (or the world is gone), 2 if another process
// already runs one of the ids. A claimant never exits for a taken id: it
// stands by until one of its range is free; it exits 3 if, once running, it
// hears a twin with a lower instance (discovery hid it during the claim).
using RobotService = service::Service<RobotOptions>;

}  // namespace shoal::robot

namespace shoal::service {

template <>
int Service<robot::RobotOptions>::Run(std::stop_token stop);

}  // namespace shoal::service
