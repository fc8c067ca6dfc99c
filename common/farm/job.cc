#include "common/farm/job.h"

#include <cstdio>
#include <exception>
#include <stdexcept>

#include "common/learn/registry.h"

namespace shoal::farm {
namespace {

JobResult Restore(const Job& job, const Spool& spool) {
  JobResult r;
  auto net = spool.LoadNetwork(job.robot_id, job.restore_version);
  if (!net) {
    r.message = "rollback of robot " + std::to_string(job.robot_id) + " to v" + std::to_string(job.restore_version) +
                ": this worker never saw that version";
    return r;
  }
  r.network = std::move(net->first);
  r.provenance = std::move(net->second);
  r.message = "v" + std::to_string(job.restore_version) + " re-issued as v" + std::to_string(job.version);
  return r;
}

// ga-sim: the robot's model fitted to its memory, the GA started from the
// network it runs (when this worker has it).
JobResult InSim(const learn::Learner& learner, const Job& job, const Spool& spool, ThreadPool& pool,
                const ga::ProgressFn& progress, const train::TrainParams& base) {
  const learn::Settings settings = learn::ParseSettings(learner, job.parameters, job.seed);
  CheckBudget(settings);
  const memory::MemoryFile m = spool.LoadMemory(job.robot_id, job.memory_id);
  learn::SimInput in{learn::FitRobotModel(m.pairs), base, nullptr};
  const auto current = job.base_version ? spool.LoadNetwork(job.robot_id, job.base_version) : std::nullopt;
  if (current) in.start = &current->first;
  learn::SimLearned l = learner.grow_in_sim(in, settings, pool, progress);
  JobResult r;
  r.network = std::move(l.network);
  r.provenance = std::move(l.provenance);
  r.generations = static_cast<int>(l.ga.history.size());
  r.score = l.ga.best_score;
  r.message = "ga-sim on " + in.model.Text() + ": mean distance " + std::to_string(r.score) + " m after " +
              std::to_string(r.generations) + " generations" + (in.start ? ", from v" + std::to_string(job.base_version) : "");
  return r;
}

}  // namespace

void CheckBudget(const learn::Settings& s, const JobBudget& b) {
  const auto& ga = s.grow.ga;
  const auto over = [](const std::string& what, double v, double max) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "parameters: %s = %.6g: over the worker's budget of %.6g", what.c_str(), v, max);
    return std::invalid_argument(buf);
  };
  if (ga.population > b.max_population) throw over("population", ga.population, b.max_population);
  if (ga.generations > b.max_generations) throw over("generations", ga.generations, b.max_generations);
  if (s.grow.hidden > b.max_hidden) throw over("hidden", s.grow.hidden, b.max_hidden);
  // Each GA restart is a whole run.
  const double evaluations =
      static_cast<double>(ga.population) * static_cast<double>(ga.generations) * static_cast<double>(s.grow.restarts);
  if (evaluations > b.max_evaluations)
    throw over(s.grow.restarts > 1 ? "population x generations x restarts" : "population x generations", evaluations,
               b.max_evaluations);
}

JobResult RunJob(const Job& job, const Spool& spool, ThreadPool& pool, const ga::ProgressFn& progress,
                 const train::TrainParams& sim_base) {
  JobResult r;
  try {
    if (job.restore_version > 0) return Restore(job, spool);
    const learn::Learner& learner = learn::FindLearner(job.learner);
    if (learner.input == learn::LearnerInput::kSimModel) return InSim(learner, job, spool, pool, progress, sim_base);
    if (learner.input != learn::LearnerInput::kMemory)
      throw std::invalid_argument("learner '" + job.learner + "' does not learn from a memory (" +
                                  (learner.input == learn::LearnerInput::kTeacherSamples
                                       ? std::string("it needs a teacher's samples: it stays onboard")
                                       : std::string("?")) +
                                  "); the farm's are " + learn::JoinNames(learn::LearnerNames(learn::LearnerInput::kMemory)) +
                                  " and ga-sim");
    const learn::Settings settings = learn::ParseSettings(learner, job.parameters, job.seed);
    CheckBudget(settings);
    const memory::MemoryFile m = spool.LoadMemory(job.robot_id, job.memory_id);
    const learn::LearnInput input{m.pairs, &m.header, spool.MemoryPath(job.robot_id, job.memory_id)};
    learn::Learned l = learn::LearnFollower(learner, input, settings.params, settings.grow, pool, progress);
    // A follower that never turns one way is no controller to push: shoal
    // learn warns of it, the farm refuses it.
    const auto per = l.built.set.per_action();
    if (per[0] == 0 || per[2] == 0)
      throw std::runtime_error(job.learner + ": the memory has no usable " +
                               (per[0] == 0 && per[2] == 0 ? std::string("turns") : per[0] == 0 ? "left turns" : "right turns") +
                               " (" + std::to_string(per[0]) + " left, " + std::to_string(per[1]) + " straight, " +
                               std::to_string(per[2]) + " right examples); no controller pushed");
    r.network = std::move(l.grown.network);
    r.provenance = std::move(l.provenance);
    r.generations = static_cast<int>(l.grown.ga.history.size());
    r.score = l.grown.score;
    r.message = job.learner + ": " + std::to_string(l.built.set.examples.size()) + " examples, score " +
                std::to_string(l.grown.score) + " after " + std::to_string(r.generations) + " generations";
  } catch (const std::exception& e) {
    r = {};
    r.message = e.what();
  }
  return r;
}

}  // namespace shoal::farm
