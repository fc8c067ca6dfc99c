// What a farm worker does with one spooled job: the learner named in the
// request, through the one learner registry (common/learn/registry.h) that
// shoal learn uses, on the spooled memory; or, for a rollback, the network
// the robot had as the version it names. No DDS: services/farm carries the
// result to the robot.
#pragma once

#include <optional>
#include <string>

#include "common/base/parallel.h"
#include "common/farm/spool.h"
#include "common/ga/elite_ga.h"
#include "common/nn/network.h"
#include "common/train/sim_task.h"

namespace shoal::farm {

struct JobResult {
  bool ok() const { return network.has_value(); }
  std::optional<nn::Network> network;
  nn::Provenance provenance;
  std::string message;  // the failure's one-line reason, or what was learned
  int generations = 0;
  double score = 0;
};

// Never throws for the job's own faults (an unknown learner, bad
// parameters, a memory missing, corrupt or too big, no training examples):
// they come back as !ok with the reason shoal learn would print.
// `sim_base` is the chapter-3 training ga-sim varies (the scenario's train { }).
JobResult RunJob(const Job& job, const Spool& spool, ThreadPool& pool, const ga::ProgressFn& progress = {},
                 const train::TrainParams& sim_base = {});

}  // namespace shoal::farm
