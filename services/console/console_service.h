// The leader console (services/README.md): pilots the formation leader
// (robot 0), hands every follower its formation assignment and, if given one,
// its first network, and shows what the robots report.
//  - scripted: --autopilot drives the leader along the scenario's course (or
//    the random autopilot), answering each tick's pose of robot 0;
//  - keyboard: a terminal UI with a live map; arrows steer and set the speed.
// Assignments and controllers go out on transient-local topics, so a robot
// that starts (or restarts) later still gets them.
#pragma once

#include <memory>
#include <stop_token>
#include <string>

#include "common/acoustics/band_plan.h"
#include "common/formation/formation.h"
#include "common/nn/network_file.h"
#include "common/sim/autopilot.h"
#include "common/transport/transport.h"
#include "services/common/service.h"

namespace shoal::console {

struct ConsoleOptions {
  formation::FormationParams params;
  sim::LeaderPlan leader;
  bool keyboard = false;          // else the autopilot
  std::shared_ptr<const nn::NetworkRecord> network;  // pushed to every follower, version 1
  double status_period_s = 5.0;   // headless: a status line this often
  bool exit_when_finished = false;
  bool quiet = false;
  std::string event_log;  // append what the console does here (common/fleet/history.h); empty: nothing
  // One band per robot (robot 0 first), published with the assignments for
  // the audio drivers; empty: the plan does not fit, bands published as 0.
  std::vector<acoustics::Band> bands;
};

// Run: Exit status 0 when stopped (or when the world finished, if asked).
using ConsoleService = service::Service<ConsoleOptions>;

}  // namespace shoal::console

namespace shoal::service {

template <>
int Service<console::ConsoleOptions>::Run(std::stop_token stop);

}  // namespace shoal::service
