#include "common/farm/job.h"

#include <exception>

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

}  // namespace

JobResult RunJob(const Job& job, const Spool& spool, ThreadPool& pool, const ga::ProgressFn& progress) {
  if (job.restore_version > 0) return Restore(job, spool);
  JobResult r;
  try {
    const learn::Learner& learner = learn::FindLearner(job.learner);
    if (learner.input != learn::LearnerInput::kMemory)
      throw std::invalid_argument("learner '" + job.learner + "' does not learn from a memory (" +
                                  (learner.input == learn::LearnerInput::kTeacherSamples
                                       ? std::string("it needs a teacher's samples: it stays onboard")
                                       : std::string("not offered by the farm yet")) +
                                  "); the farm's are " + learn::JoinNames(learn::LearnerNames(learn::LearnerInput::kMemory)));
    const learn::Settings settings = learn::ParseSettings(learner, job.parameters, job.seed);
    const memory::MemoryFile m = spool.LoadMemory(job.robot_id, job.memory_id);
    const learn::LearnInput input{m.pairs, &m.header, spool.MemoryPath(job.robot_id, job.memory_id)};
    learn::Learned l = learn::LearnFollower(learner, input, settings.params, settings.grow, pool, progress);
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
