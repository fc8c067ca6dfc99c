// One learning farm worker as a DDS participant (services/README.md, "The
// learning farm"). It spools every robot's memory and every learn request it
// hears, acknowledges a request (LEARN_QUEUED) once both are on its disk,
// runs the requests it owns (common/farm/ownership.h) one at a time through
// the learner registry, publishes progress (LEARN_RUNNING, generation, best
// fitness) at `progress_period_s`, then the controller under the version the
// robot named, and LEARN_DONE; or LEARN_FAILED with the reason. Its own
// heartbeat goes out on shoal/farm_worker; it hears the other workers' and
// takes over a dead one's requests after `deadline_s`.
#pragma once

#include <cstdint>
#include <stop_token>
#include <string>

#include "common/farm/spool.h"
#include "common/train/sim_task.h"
#include "common/transport/transport.h"
#include "services/common/service.h"

namespace shoal::farm {

struct FarmOptions {
  uint32_t worker_id = 1;
  std::string spool;            // this worker's own folder
  SpoolLimits limits;
  int threads = 0;              // for the GA's fitness (0: all cores; the result does not depend on it)
  double heartbeat_s = 0.25;
  double deadline_s = 1.5;      // a worker not heard for this long is gone
  double progress_period_s = 0.5;
  double memory_wait_s = 5.0;   // a request whose memory has not arrived by then fails
  double hand_on_s = 1.0;       // a newly spooled request goes to the other workers this long after
  // Listen this long (for other workers, what they did while this one was
  // down, pushed versions) before running jobs. Longer than the DDS
  // discovery's announcement period (3 s in Fast DDS after its first burst):
  // on a loaded machine a peer missed in the burst is heard only then.
  double startup_s = 3.5;
  // Pause this long when a worker is heard for the first time (or restarted),
  // for the controllers it pushed while this one did not hear it.
  double newcomer_s = 1.0;
  uint32_t max_queued_per_robot = 4;  // more queued requests from one robot are refused (a flood)
  train::TrainParams sim_base;        // ga-sim's chapter-3 training (the scenario's train { })
  bool quiet = false;
  std::string event_log;  // append what this worker does here (common/fleet/history.h); empty: nothing
};

// Run: 0 when stopped; throws std::runtime_error if the spool cannot be made.
using FarmService = service::Service<FarmOptions>;

}  // namespace shoal::farm

namespace shoal::service {

template <>
int Service<farm::FarmOptions>::Run(std::stop_token stop);

}  // namespace shoal::service
