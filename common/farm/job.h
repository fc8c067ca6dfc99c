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
#include "common/learn/registry.h"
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

// What one request may ask of a worker. Any robot identity may send one
// (common/security/README.md), and the learners' own ranges (population and
// generations up to 10^6) let a single request ask for a 10^6-network GA,
// hundreds of GB: the worker refuses more than this at admission, and again
// before it runs a job handed on or spooled. The defaults ask 30-50 networks
// for 100-200 generations.
struct JobBudget {
  int max_population = 10000;
  int max_generations = 100000;
  int max_hidden = 64;             // the scenario's own bound on a network's hidden nodes
  double max_evaluations = 1e6;    // population x generations (x restarts)
};
// At the bounds, two generations of networks (8 inputs, 64 hidden, 3
// outputs, as doubles) take 123 MB.
// Throws std::invalid_argument "parameters: population x generations = ...:
// over the worker's budget of ..." naming what is over.
void CheckBudget(const learn::Settings& s, const JobBudget& budget = {});

// Never throws for the job's own faults (an unknown learner, bad
// parameters, a memory missing, corrupt or too big, no training examples):
// they come back as !ok with the reason shoal learn would print.
// `sim_base` is the chapter-3 training ga-sim varies (the scenario's train { }).
JobResult RunJob(const Job& job, const Spool& spool, ThreadPool& pool, const ga::ProgressFn& progress = {},
                 const train::TrainParams& sim_base = {});

}  // namespace shoal::farm
