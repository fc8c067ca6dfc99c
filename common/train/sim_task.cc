#include "common/train/sim_task.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_set>

#include "common/base/check.h"
#include "common/control/network_controller.h"

namespace shoal::train {

void TaskParams::Validate() const {
  sim.Validate();
  leader.Validate();
  SHOAL_THROW_UNLESS(min_steps >= 1 && min_steps <= max_steps,
                     "min_steps/max_steps: expected 1 <= min_steps <= max_steps (got " + std::to_string(min_steps) + ", " +
                         std::to_string(max_steps) + ")");
  SHOAL_THROW_UNLESS(start_distance > 0, "start_distance_m: expected > 0");
  SHOAL_THROW_UNLESS(start_heading_jitter >= 0 && start_heading_jitter <= M_PI,
                     "start_heading_jitter_deg: expected 0..180");
  SHOAL_THROW_UNLESS(tests >= 1, "tests_per_evaluation: expected >= 1");
  SHOAL_THROW_UNLESS(seek_min_distance > 0 && seek_min_distance <= seek_max_distance,
                     "seek_min_distance_m/seek_max_distance_m: expected 0 < min <= max");
  SHOAL_THROW_UNLESS(seek_area_weight >= 0, "seek_area_weight: expected >= 0");
}

namespace {

double OneTest(control::Controller& follower, const TaskParams& p, Rng& rng) {
  const double heading = rng.Uniform(-M_PI, M_PI);
  sim::RobotState leader{{0, 0}, heading, 0};
  sim::RobotState me;
  if (p.task == Task::kFollow) {
    me.pos = {-p.start_distance * std::cos(heading), -p.start_distance * std::sin(heading)};
    me.heading = heading + rng.Uniform(-p.start_heading_jitter, p.start_heading_jitter);
  } else {
    const double bearing = rng.Uniform(-M_PI, M_PI);
    const double d = rng.Uniform(p.seek_min_distance, p.seek_max_distance);
    me.pos = {d * std::cos(bearing), d * std::sin(bearing)};
    me.heading = rng.Uniform(-M_PI, M_PI);
  }
  sim::World world(p.sim, {leader, me});
  sim::RandomAutopilot pilot(p.leader);
  follower.Reset();
  const int steps = p.min_steps + static_cast<int>(rng.UniformInt(static_cast<uint32_t>(p.max_steps - p.min_steps + 1)));
  const bool noisy = p.sim.sensor_noise > 0;
  std::unordered_set<uint64_t> cells;
  double sum = 0;
  sim::Action actions[2];
  for (int k = 0; k < steps; ++k) {
    actions[0] = pilot.Next(world.robot(0), p.sim, rng);
    actions[1] = follower.Act(world.Hear(1, 0, noisy ? &rng : nullptr));
    world.Step(actions);
    sum += sim::Distance(world.robot(0).pos, world.robot(1).pos);
    if (p.task == Task::kSeek) {
      const auto cx = static_cast<int64_t>(std::floor(world.robot(1).pos.x));
      const auto cy = static_cast<int64_t>(std::floor(world.robot(1).pos.y));
      cells.insert(static_cast<uint64_t>(cx) * 0x9e3779b97f4a7c15ULL ^ static_cast<uint64_t>(cy));
    }
  }
  const double mean = sum / steps;
  if (p.task == Task::kFollow) return mean;
  const double reachable = 1.0 + steps * p.sim.top_speed * p.sim.dt;
  return mean - p.seek_area_weight * std::min(1.0, static_cast<double>(cells.size()) / reachable);
}

}  // namespace

double EvaluateController(control::Controller& follower, const TaskParams& p, Rng& rng) {
  double sum = 0;
  for (int t = 0; t < p.tests; ++t) sum += OneTest(follower, p, rng);
  return sum / p.tests;
}

double EvaluateNetwork(const nn::Network& net, const TaskParams& p, Rng& rng) {
  // The controller only borrows the network for this evaluation.
  std::shared_ptr<const nn::Network> view(&net, [](const nn::Network*) {});
  control::NetworkController c(view, control::BodyLimits::From(p.sim));
  return EvaluateController(c, p, rng);
}

nn::Network GenomeToNetwork(const ga::Genome& g, const nn::NetworkShape& shape) {
  std::vector<nn::TransferFunction> t(g.genes.size());
  for (size_t i = 0; i < t.size(); ++i) t[i] = static_cast<nn::TransferFunction>(g.genes[i]);
  return nn::Network(shape, g.weights, std::move(t));
}

ga::Genome NetworkToGenome(const nn::Network& net) {
  ga::Genome g;
  g.weights = net.weights();
  for (auto t : net.transfer()) g.genes.push_back(static_cast<uint8_t>(t));
  return g;
}

TrainResult GrowController(const TrainParams& p, ThreadPool& pool, const std::optional<nn::Network>& seed_network,
                           const ga::ProgressFn& progress) {
  p.task.Validate();
  p.shape.Validate();
  ga::EliteGa ga(p.ga, p.shape.weight_count(), p.shape.hidden, nn::kTransferFunctionCount);
  std::optional<ga::Genome> seed;
  if (seed_network) {
    SHOAL_THROW_UNLESS(seed_network->shape().weight_count() == p.shape.weight_count() &&
                           seed_network->shape().hidden == p.shape.hidden,
                       "seed network shape does not match the network being grown");
    seed = NetworkToGenome(*seed_network);
  }
  const nn::NetworkShape shape = p.shape;
  auto fitness = [&](const ga::Genome& g, Rng& rng) { return EvaluateNetwork(GenomeToNetwork(g, shape), p.task, rng); };
  ga::GaResult r = ga.Run(fitness, pool, seed, progress);
  return {GenomeToNetwork(r.best, shape), std::move(r)};
}

}  // namespace shoal::train
