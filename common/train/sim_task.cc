#include "common/train/sim_task.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>
#include <string>
#include <unordered_set>

#include "common/base/arith.h"
#include "common/base/check.h"
#include "common/control/network_controller.h"
#include "common/train/vector_lanes.h"

namespace shoal::train {
namespace {

std::string Num(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

}  // namespace

void TaskParams::Validate() const {
  sim.Validate();
  leader.Validate();
  SHOAL_THROW_UNLESS(min_steps >= 1 && min_steps <= max_steps,
                     "min_steps/max_steps: expected 1 <= min_steps <= max_steps (got " + std::to_string(min_steps) + ", " +
                         std::to_string(max_steps) + ")");
  SHOAL_THROW_UNLESS(start_distance > 0, "start_distance_m: expected > 0");
  SHOAL_THROW_UNLESS(std::isfinite(start_distance_max) && (start_distance_max == 0 || start_distance_max >= start_distance),
                     "start_distance_max_m = " + std::to_string(start_distance_max) +
                         ": expected 0 (off) or >= start_distance_m (" + std::to_string(start_distance) + ")");
  SHOAL_THROW_UNLESS(start_distance_max == 0 || (task == Task::kFollow && !sibling_pair),
                     "start_distance_max_m: only for the follow task of one follower");
  SHOAL_THROW_UNLESS(start_heading_jitter >= 0 && start_heading_jitter <= M_PI,
                     "start_heading_jitter_deg: expected 0..180");
  SHOAL_THROW_UNLESS(tests >= 1, "tests_per_evaluation: expected >= 1");
  SHOAL_THROW_UNLESS(seek_min_distance > 0 && seek_min_distance <= seek_max_distance,
                     "seek_min_distance_m/seek_max_distance_m: expected 0 < min <= max");
  SHOAL_THROW_UNLESS(seek_area_weight >= 0, "seek_area_weight: expected >= 0");
  SHOAL_THROW_UNLESS(!sibling_pair || task == Task::kFollow, "sibling_pair: only for the follow task");
  SHOAL_THROW_UNLESS(contact_penalty >= 0, "contact_penalty_m: expected >= 0");
  SHOAL_THROW_UNLESS(std::isfinite(reversal_penalty) && reversal_penalty >= 0,
                     "reversal_penalty_m_s = " + std::to_string(reversal_penalty) + ": expected >= 0");
  SHOAL_THROW_UNLESS(reversal_penalty == 0 || (task == Task::kFollow && !sibling_pair),
                     "reversal_penalty_m_s: only for the follow task of one follower");
  SHOAL_THROW_UNLESS(std::isfinite(keep_distance) && keep_distance >= 0,
                     "keep_distance_m = " + Num(keep_distance) + ": expected >= 0");
  SHOAL_THROW_UNLESS(std::isfinite(too_close_weight) && too_close_weight >= 0,
                     "too_close_weight = " + Num(too_close_weight) + ": expected >= 0");
  SHOAL_THROW_UNLESS(keep_distance == 0 || (task == Task::kFollow && !sibling_pair),
                     "keep_distance_m: only for the follow task of one follower");
  repel.Validate();
}

bool CostIsDistance(const TaskParams& p) {
  return p.task == Task::kFollow && !p.sibling_pair && p.keep_distance <= 0 && p.reversal_penalty <= 0;
}

std::string CostKind(const TaskParams& p) {
  if (p.task == Task::kSeek) return "seek cost";
  if (CostIsDistance(p)) return "mean distance to leader, m";
  std::string s = p.sibling_pair ? "mean distance of two siblings to their leader" : "mean distance to leader";
  if (p.keep_distance > 0)
    s += ", each step closer than " + Num(p.keep_distance) + " m costing " + Num(p.too_close_weight) +
         "x the shortfall more";
  if (p.reversal_penalty > 0) s += ", plus " + Num(p.reversal_penalty) + " m per turn reversal per second";
  if (p.sibling_pair && p.contact_penalty > 0) s += ", plus " + Num(p.contact_penalty) + " m x the share of steps in contact";
  return s + ", m";
}

TestStart DrawStart(const TaskParams& p, Rng& rng) {
  TestStart t;
  const double heading = rng.Uniform(-M_PI, M_PI);
  t.leader = {{0, 0}, heading, 0};
  if (p.task == Task::kFollow) {
    const double jitter = rng.Uniform(-p.start_heading_jitter, p.start_heading_jitter);
    // Drawn only when asked for, so that every fixed-distance run keeps its draws.
    const double d = p.start_distance_max > p.start_distance ? rng.Uniform(p.start_distance, p.start_distance_max)
                                                              : p.start_distance;
    t.follower.pos = {-d * std::cos(heading), -d * std::sin(heading)};
    t.follower.heading = heading + jitter;
  } else {
    const double bearing = rng.Uniform(-M_PI, M_PI);
    const double d = rng.Uniform(p.seek_min_distance, p.seek_max_distance);
    t.follower.pos = {d * std::cos(bearing), d * std::sin(bearing)};
    t.follower.heading = rng.Uniform(-M_PI, M_PI);
  }
  t.steps = p.min_steps + static_cast<int>(rng.UniformInt(static_cast<uint32_t>(p.max_steps - p.min_steps + 1)));
  return t;
}

namespace {

// What a test accumulates step by step, and its score.
struct TestTally {
  double sum = 0;  // of leader-follower distances
  std::unordered_set<uint64_t> cells;  // seek: 1-m cells visited
  int reversals = 0, last_turn = 0;    // follow with a reversal penalty: the turn command's sign flips

  void Turn(const TaskParams& p, double turn) {
    const double straight = 0.1 * p.sim.max_turn_per_step();
    const int sign = turn > straight ? 1 : turn < -straight ? -1 : 0;
    if (sign == 0) return;
    reversals += last_turn != 0 && sign != last_turn;
    last_turn = sign;
  }

  void Add(const TaskParams& p, sim::Vec2 leader, sim::Vec2 follower) {
    const double d = sim::Distance(leader, follower);
    // The vector lanes add the same terms in this order: their scores match bit for bit.
    sum += p.keep_distance > 0 ? d + p.too_close_weight * std::max(0.0, p.keep_distance - d) : d;
    if (p.task == Task::kSeek) {
      const auto cx = static_cast<int64_t>(std::floor(follower.x));
      const auto cy = static_cast<int64_t>(std::floor(follower.y));
      cells.insert(static_cast<uint64_t>(cx) * 0x9e3779b97f4a7c15ULL ^ static_cast<uint64_t>(cy));
    }
  }
  double Score(const TaskParams& p, int steps) const {
    const double mean = sum / steps;
    if (p.task == Task::kFollow) {
      if (p.reversal_penalty == 0) return mean;
      return mean + p.reversal_penalty * reversals / (steps * p.sim.dt);
    }
    const double reachable = 1.0 + steps * p.sim.top_speed * p.sim.dt;
    return mean - p.seek_area_weight * std::min(1.0, static_cast<double>(cells.size()) / reachable);
  }
  void Clear() {
    sum = 0;
    cells.clear();
    reversals = last_turn = 0;
  }
};

// One random test of any controller, in a World.
class WorldTest {
 public:
  WorldTest(control::Controller& follower, const TaskParams& p, Rng& rng) : follower_(&follower), p_(&p), rng_(&rng) {}

  void Start() {
    const TestStart t = DrawStart(*p_, *rng_);
    world_.emplace(p_->sim, std::vector<sim::RobotState>{t.leader, t.follower});
    pilot_.emplace(p_->leader);
    follower_->Reset();
    steps_ = t.steps;
    k_ = 0;
    tally_.Clear();
  }
  // One world step; false once the test is over.
  bool Step() {
    sim::World& world = *world_;
    actions_[0] = pilot_->Next(world.robot(0), p_->sim, *rng_);
    actions_[1] = follower_->Act(world.Hear(1, 0, p_->sim.sensor_noise > 0 ? rng_ : nullptr));
    tally_.Turn(*p_, actions_[1].turn);
    world.Step(actions_);
    tally_.Add(*p_, world.robot(0).pos, world.robot(1).pos);
    return ++k_ < steps_;
  }
  double Score() const { return tally_.Score(*p_, steps_); }

 private:
  control::Controller* follower_;
  const TaskParams* p_;
  Rng* rng_;
  std::optional<sim::World> world_;
  std::optional<sim::RandomAutopilot> pilot_;
  sim::Action actions_[2];
  int steps_ = 0, k_ = 0;
  TestTally tally_;
};

// One random test of a network in progress, stepped with the world's own
// arithmetic (sim::body) but without a World: a test is one long chain of
// dependent divisions and libm calls, so a core stepping one test waits most
// of the time; stepping each part of a step across many lanes in turn lets it
// overlap their chains. Each lane draws from its own generator in the order
// a World-stepped test does, so with libm's turns (kLibmTurns) scores match
// WorldTest's bit for bit.
struct NetworkLane {
  const nn::Network* net = nullptr;
  Rng* rng = nullptr;
  std::optional<sim::RandomAutopilot> pilot;
  sim::RobotState leader, me;
  double leader_cos = 1, leader_sin = 0, me_cos = 1, me_sin = 0;
  sim::Action leader_action, me_action;
  sim::SensorReading heard;
  int steps = 0, k = 0, tests_done = 0;
  double total = 0;
  TestTally tally;

  void Start(const TaskParams& p) {
    const TestStart t = DrawStart(p, *rng);
    leader = t.leader;
    me = t.follower;
    sim::body::Place(leader, leader_cos, leader_sin);
    sim::body::Place(me, me_cos, me_sin);
    pilot.emplace(p.leader);
    steps = t.steps;
    k = 0;
    tally.Clear();
  }
};

// One sibling-pair evaluation (see the header); both followers share `net`.
double SiblingPairScore(const nn::Network& net, const TaskParams& p, Rng& rng) {
  std::shared_ptr<const nn::Network> view(&net, [](const nn::Network*) {});
  const control::BodyLimits body = control::BodyLimits::From(p.sim);
  control::NetworkController first(view, body), second(view, body);
  sim::SimParams sp = p.sim;
  sp.collisions = true;
  const double level = formation::RepelLevel(p.sim, p.repel), yield_level = formation::YieldLevel(p.sim, p.repel);
  const double max_turn = p.sim.max_turn_per_step();
  const bool noisy = p.sim.sensor_noise > 0;
  double total = 0;
  for (int t = 0; t < p.tests; ++t) {
    const double heading = rng.Uniform(-M_PI, M_PI);
    const sim::Vec2 back{-std::cos(heading), -std::sin(heading)}, side{-std::sin(heading), std::cos(heading)};
    sim::RobotState leader{{0, 0}, heading, 0}, a, b;
    a.pos = (1.5 * p.start_distance) * back + 0.75 * side;
    b.pos = (1.5 * p.start_distance) * back + (-0.75) * side;
    a.heading = heading + rng.Uniform(-p.start_heading_jitter, p.start_heading_jitter);
    b.heading = heading + rng.Uniform(-p.start_heading_jitter, p.start_heading_jitter);
    sim::World world(sp, {leader, a, b});
    sim::RandomAutopilot pilot(p.leader);
    first.Reset();
    second.Reset();
    const int steps = p.min_steps + static_cast<int>(rng.UniformInt(static_cast<uint32_t>(p.max_steps - p.min_steps + 1)));
    double sum = 0;
    int contact_steps = 0;
    sim::Action actions[3];
    for (int k = 0; k < steps; ++k) {
      actions[0] = pilot.Next(world.robot(0), p.sim, rng);
      const sim::SensorReading one_hears_two = world.Hear(1, 2, noisy ? &rng : nullptr);
      const sim::SensorReading two_hears_one = world.Hear(2, 1, noisy ? &rng : nullptr);
      actions[1] = first.Act(world.Hear(1, 0, noisy ? &rng : nullptr));
      actions[1].turn += formation::RepelTurn(std::span(&one_hears_two, 1), level, p.repel, max_turn);
      actions[1].speed *= formation::YieldSpeed(std::span(&one_hears_two, 1), yield_level, p.repel);
      actions[2] = second.Act(world.Hear(2, 0, noisy ? &rng : nullptr));
      actions[2].turn += formation::RepelTurn(std::span(&two_hears_one, 1), level, p.repel, max_turn);
      actions[2].speed *= formation::YieldSpeed(std::span(&two_hears_one, 1), yield_level, p.repel);
      world.Step(actions);
      if (!world.last_contacts().empty()) ++contact_steps;
      sum += sim::Distance(world.robot(0).pos, world.robot(1).pos) + sim::Distance(world.robot(0).pos, world.robot(2).pos);
    }
    total += sum / (2 * steps) + p.contact_penalty * contact_steps / steps;
  }
  return total / p.tests;
}

}  // namespace

bool Batchable(const nn::Network& net, const TaskParams& p) {
  const nn::NetworkShape& s = net.shape();
  return s.history == 1 && s.input_transform == nn::InputTransform::kRaw &&
         s.output_kind == nn::OutputKind::kContinuous && s.outputs == 2 &&
         (s.inputs == 2 || s.inputs == 3) && !p.sim.collisions && !p.sibling_pair && p.reversal_penalty == 0;
}

namespace {

template <void (*SinCosFn)(double, double&, double&)>
void StepLanes(std::span<const nn::Network* const> nets, const TaskParams& p, std::span<Rng> rngs,
               std::span<double> scores) {
  const sim::SimParams& sp = p.sim;
  sp.Validate();
  const control::BodyLimits body = control::BodyLimits::From(sp);
  const double cos_ear = std::cos(sp.sensor_angle), sin_ear = std::sin(sp.sensor_angle);
  const bool noisy = sp.sensor_noise > 0;
  std::vector<NetworkLane> lanes(nets.size());
  std::vector<size_t> active;
  // One forward call for all lanes when their networks share a shape (a GA's
  // always do): inputs gathered lane after lane, outputs 2 per lane.
  bool same_shape = true;
  for (const nn::Network* n : nets) {
    const nn::NetworkShape &a = n->shape(), &b = nets.front()->shape();
    same_shape = same_shape && a.inputs == b.inputs && a.hidden == b.hidden && a.outputs == b.outputs;
  }
  std::vector<const nn::Network*> step_nets(nets.size());
  std::vector<double> xs(nets.size() * 3), ys(nets.size() * 2);
  for (size_t i = 0; i < lanes.size(); ++i) {
    lanes[i].net = nets[i];
    lanes[i].rng = &rngs[i];
    lanes[i].Start(p);
    active.push_back(i);
  }
  while (!active.empty()) {
    for (size_t i : active) {
      NetworkLane& l = lanes[i];
      l.leader_action = l.pilot->Next(l.leader, sp, *l.rng);
    }
    for (size_t i : active) {
      NetworkLane& l = lanes[i];
      const double vol = sim::body::Volume(l.leader, sp);
      const sim::Vec2 le = sim::body::LeftEar(l.me, l.me_cos, l.me_sin, sp.sensor_offset, cos_ear, sin_ear);
      const sim::Vec2 re = sim::body::RightEar(l.me, l.me_cos, l.me_sin, sp.sensor_offset, cos_ear, sin_ear);
      l.heard = {sim::body::Intensity(le, l.leader.pos, vol, sp.left_gain, sp),
                 sim::body::Intensity(re, l.leader.pos, vol, sp.right_gain, sp)};
    }
    if (noisy)
      for (size_t i : active) sim::body::AddNoise(lanes[i].heard, sp, *lanes[i].rng);
    for (size_t a = 0; a < active.size(); ++a) {
      const NetworkLane& l = lanes[active[a]];
      const size_t ni = static_cast<size_t>(l.net->shape().inputs);
      // ForwardMany reads ni inputs a lane; lanes of mixed shapes go one by one.
      double* x = &xs[a * (same_shape ? ni : 3)];
      x[0] = l.heard.left;
      x[1] = l.heard.right;
      if (ni == 3) x[2] = 0.5 * (l.heard.left + l.heard.right);
      step_nets[a] = l.net;
      if (!same_shape) l.net->Forward(std::span<const double>(x, ni), std::span<double>(&ys[a * 2], 2));
    }
    if (same_shape) nn::Network::ForwardMany(std::span(step_nets.data(), active.size()), xs, ys);
    for (size_t a = 0; a < active.size(); ++a) {
      NetworkLane& l = lanes[active[a]];
      l.me_action = control::NetworkController::ContinuousAction(&ys[a * 2], l.net->shape(), body);
      sim::body::Move<SinCosFn>(l.leader, l.leader_cos, l.leader_sin, l.leader_action, sp);
      sim::body::Move<SinCosFn>(l.me, l.me_cos, l.me_sin, l.me_action, sp);
    }
    for (size_t a = 0; a < active.size();) {
      NetworkLane& l = lanes[active[a]];
      l.tally.Add(p, l.leader.pos, l.me.pos);
      if (++l.k < l.steps) {
        ++a;
        continue;
      }
      l.total += l.tally.Score(p, l.steps);
      if (++l.tests_done < p.tests) {
        l.Start(p);
        ++a;
      } else {
        scores[active[a]] = l.total / p.tests;
        active.erase(active.begin() + static_cast<ptrdiff_t>(a));
      }
    }
  }
}

}  // namespace

void EvaluateNetworks(std::span<const nn::Network* const> nets, const TaskParams& p, std::span<Rng> rngs,
                      std::span<double> scores) {
  SHOAL_DEMAND(nets.size() == rngs.size() && nets.size() == scores.size());
  for (const nn::Network* n : nets) SHOAL_DEMAND(Batchable(*n, p));
  if (p.stepping == LaneStepping::kVector && VectorStepable(nets, p))
    StepVectorLanes(nets, p, rngs, scores);
  else if (p.stepping == LaneStepping::kLibmTurns)
    StepLanes<sim::body::LibmSinCos>(nets, p, rngs, scores);
  else
    StepLanes<SinCos>(nets, p, rngs, scores);
}

double EvaluateController(control::Controller& follower, const TaskParams& p, Rng& rng) {
  SHOAL_THROW_UNLESS(!p.sibling_pair, "sibling_pair: a tree follower is grown as a network (train-sim)");
  WorldTest lane(follower, p, rng);
  double sum = 0;
  for (int t = 0; t < p.tests; ++t) {
    lane.Start();
    while (lane.Step()) {
    }
    sum += lane.Score();
  }
  return sum / p.tests;
}

double EvaluateNetwork(const nn::Network& net, const TaskParams& p, Rng& rng) {
  if (p.sibling_pair) return SiblingPairScore(net, p, rng);
  double score = 0;
  if (Batchable(net, p)) {
    const nn::Network* one[1] = {&net};
    EvaluateNetworks(one, p, std::span<Rng>(&rng, 1), std::span<double>(&score, 1));
    return score;
  }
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
  auto fitness = [&](std::span<const ga::Genome* const> genomes, std::span<Rng> rngs, std::span<double> scores) {
    std::vector<nn::Network> nets;
    nets.reserve(genomes.size());
    for (const ga::Genome* g : genomes) nets.push_back(GenomeToNetwork(*g, shape));
    if (Batchable(nets.front(), p.task)) {
      std::vector<const nn::Network*> lanes;
      for (const auto& n : nets) lanes.push_back(&n);
      EvaluateNetworks(lanes, p.task, rngs, scores);
      return;
    }
    for (size_t i = 0; i < nets.size(); ++i) scores[i] = EvaluateNetwork(nets[i], p.task, rngs[i]);
  };
  const int threads = std::max(1, pool.size());
  const int batch = p.lanes > 0 ? p.lanes : (p.ga.population + threads - 1) / threads;
  ga::GaResult r = ga.Run(fitness, std::max(1, batch), pool, seed, progress);
  return {GenomeToNetwork(r.best, shape), std::move(r)};
}

}  // namespace shoal::train
