#include "common/observer/observe.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace shoal::observer {

ObservedController::ObservedController(std::unique_ptr<control::Controller> inner, const control::BodyLimits& body,
                                       bool take_over)
    : inner_(std::move(inner)), body_(body), take_over_(take_over) {
  if (!inner_) throw std::invalid_argument("ObservedController: no controller");
}

sim::Action ObservedController::Act(const sim::SensorReading& r) {
  sim::Action a = inner_->Act(r);
  if (observer_ && take_over_ && observer_->last().escaping) {
    // The memory's actions are whole turns (the convention: -1 left, a positive turn).
    a.turn = -observer_->last().escape_action * body_.max_turn_per_step;
    ++taken_over_;
  }
  memory::SensorActionPair q{.left = r.left,
                             .intensity = 0.5 * (r.left + r.right),
                             .right = r.right,
                             .action = memory::DiscreteAction(a.turn, kStraightFraction * body_.max_turn_per_step),
                             .turn = a.turn,
                             .speed = a.speed,
                             .tick = pairs_.size()};
  pairs_.push_back(q);
  const Observation* o = observer_ ? &observer_->Update(q) : nullptr;
  if (on_pair) on_pair(q, o);
  return a;
}

void ObservedController::Reset() {
  inner_->Reset();
  if (observer_) observer_->Reset();
}

GraphController::GraphController(GraphObserver observer, const control::BodyLimits& body, double speed_fraction)
    : observer_(std::move(observer)), body_(body), speed_fraction_(speed_fraction) {
  if (!(speed_fraction > 0 && speed_fraction <= 1))
    throw std::invalid_argument("graph controller: speed_fraction = " + std::to_string(speed_fraction) + ": expected 0 < f <= 1");
}

sim::Action GraphController::Act(const sim::SensorReading& r) {
  memory::SensorActionPair q{.left = r.left, .intensity = 0.5 * (r.left + r.right), .right = r.right, .tick = tick_++};
  int best = -1;
  int8_t choice = 0;
  bool chosen_postulated = false;
  // The last action first, then straight: a tie keeps what the robot is doing.
  const int8_t order[3] = {last_, static_cast<int8_t>(last_ == 0 ? -1 : 0), static_cast<int8_t>(last_ == 1 ? -1 : 1)};
  for (int8_t a : order) {
    q.action = a;
    bool postulated = false;
    const int c = observer_.LocateNext(q, nullptr, &postulated);
    if (c < 0) continue;
    const int d = observer_.nodes()[static_cast<size_t>(c)].to_goal;
    if (d < 0) continue;
    if (best < 0 || d < best) best = d, choice = a, chosen_postulated = postulated;
  }
  if (best < 0) ++unlocated_, choice = 0;
  on_postulated_ += chosen_postulated;
  q.action = choice;
  q.turn = -choice * body_.max_turn_per_step;
  q.speed = speed_fraction_ * body_.top_speed;
  observer_.Update(q);
  last_ = choice;
  return {q.turn, q.speed};
}

void GraphController::Reset() {
  observer_.Reset();
  last_ = 0;
  tick_ = 0;
}

void DetectionParams::Validate() const {
  formation.Validate();
  observer.Validate();
  graph.Validate();
  goal.Validate();
  auto s = [](double v) { return std::to_string(v); };
  if (robot < 1 || robot >= formation.robots)
    throw std::invalid_argument("detection: robot " + std::to_string(robot) + ": expected a follower, 1.." +
                                std::to_string(formation.robots - 1));
  if (!(memory_from_s >= 0 && memory_from_s < build_at_s))
    throw std::invalid_argument("detection: memory_from_s = " + s(memory_from_s) + ": expected 0 <= s < build_at_s (" +
                                s(build_at_s) + ")");
  if (!(build_at_s < formation.duration))
    throw std::invalid_argument("detection: build_at_s = " + s(build_at_s) + ": expected before the formation's end (" +
                                s(formation.duration) + " s)");
  if (!(count_after_build_s >= 0))
    throw std::invalid_argument("detection: count_after_build_s = " + s(count_after_build_s) + ": expected >= 0");
  for (const auto& e : formation.events)
    if (e.robot == robot && e.at_s < build_at_s + count_after_build_s)
      throw std::invalid_argument("detection: the fault at " + s(e.at_s) + " s comes before the observer watches (from " +
                                  s(build_at_s + count_after_build_s) + " s: build_at_s + count_after_build_s)");
}

int Crossings(const std::vector<float>& s, size_t from, size_t to, double threshold) {
  int n = 0;
  bool above = false;
  for (size_t i = from; i < std::min(to, s.size()); ++i) {
    const bool now = s[i] > threshold;
    if (now && !above) ++n;
    above = now;
  }
  return n;
}

DetectionRun RunDetection(const DetectionParams& p, const sim::LeaderPlan& plan,
                          const formation::ControllerFactory& make_controller, uint64_t seed, bool fault) {
  p.Validate();
  formation::FormationParams f = p.formation;
  f.seed = seed;
  f.record = false;
  DetectionRun run;
  run.seed = seed;
  run.fault = fault && !f.events.empty();
  if (!run.fault) f.events.clear();
  const double dt = f.sim.dt;
  auto tick_of = [&](double s) { return static_cast<uint64_t>(std::llround(s / dt)); };
  uint64_t fault_tick = UINT64_MAX;
  for (const auto& e : f.events)
    if (e.robot == p.robot) fault_tick = std::min(fault_tick, tick_of(e.at_s));
  if (run.fault && fault_tick == UINT64_MAX)
    throw std::invalid_argument("detection: no event changes robot " + std::to_string(p.robot));
  run.fault_at_s = run.fault ? static_cast<double>(fault_tick) * dt : 0;
  const uint64_t build = tick_of(p.build_at_s), from = tick_of(p.memory_from_s);
  const uint64_t count_from = tick_of(p.build_at_s + p.count_after_build_s);
  run.count_from = count_from - build;
  anytime::DeliberatorParams gp = p.goal;
  gp.enabled = true;
  auto goal = std::make_unique<anytime::Deliberator>(gp, dt);
  std::optional<GraphObserver> observer;
  const auto body = control::BodyLimits::From(f.sim);
  formation::ControllerFactory factory = [&](int robot) -> std::unique_ptr<control::Controller> {
    auto inner = make_controller(robot);
    if (robot != p.robot) return inner;
    auto watched = std::make_unique<ObservedController>(std::move(inner), body, false);
    ObservedController* w = watched.get();
    w->on_pair = [&, w](const memory::SensorActionPair& q, const Observation* o) {
      if (goal->OnReading(q.tick, q.left, q.right) == anytime::Step::kNoticed) {
        if (q.tick >= count_from) run.goal_alarm_ticks.push_back(q.tick);
        // Watching again at once, as after a false alarm the robot would.
        goal = std::make_unique<anytime::Deliberator>(gp, dt);
      }
      if (o) run.surprise_rate.push_back(static_cast<float>(o->surprise_rate));
      if (q.tick + 1 == build) {
        const auto& all = w->pairs();
        observer.emplace(GraphObserver::FromMemory(
            std::span(all).subspan(from, all.size() - from), p.graph, p.observer, dt));
        run.clusters = observer->experienced();
        run.postulated = observer->postulated();
        w->set_observer(&*observer);
      }
    };
    return watched;
  };
  std::unique_ptr<sim::LeaderPilot> pilot = plan.MakePilot();
  formation::RunFormation(f, *pilot, plan.start_heading, plan.start, factory, {});
  run.fault_index = run.fault ? static_cast<size_t>(fault_tick - build) : run.surprise_rate.size();
  for (uint64_t t : run.goal_alarm_ticks) {
    if (t < fault_tick) ++run.goal_alarms_before;
    else if (!run.goal_delay_s) run.goal_delay_s = static_cast<double>(t - fault_tick) * dt;
  }
  for (size_t i = run.count_from; i < run.surprise_rate.size(); ++i) {
    double& m = i < run.fault_index ? run.max_surprise_before : run.max_surprise_after;
    m = std::max(m, static_cast<double>(run.surprise_rate[i]));
  }
  return run;
}

void ScoreSurprise(DetectionRun* run, double threshold, double dt) {
  run->surprise_alarms_before = Crossings(run->surprise_rate, run->count_from, run->fault_index, threshold);
  run->surprise_delay_s.reset();
  if (!run->fault) return;
  for (size_t i = run->fault_index; i < run->surprise_rate.size(); ++i)
    if (run->surprise_rate[i] > threshold) {
      run->surprise_delay_s = static_cast<double>(i - run->fault_index) * dt;
      return;
    }
}

double CalibrateThreshold(const std::vector<DetectionRun>& quiet, int allowed) {
  auto alarms = [&](double th) {
    int n = 0;
    for (const auto& r : quiet) n += Crossings(r.surprise_rate, r.count_from, r.surprise_rate.size(), th);
    return n;
  };
  // Alarms fall as the threshold rises (not strictly: a rate hovering at a
  // lower threshold may cross a higher one more often), so the bisection's
  // answer is checked and nudged up until it holds.
  double lo = 0, hi = 1;
  for (int i = 0; i < 40; ++i) {
    const double mid = 0.5 * (lo + hi);
    (alarms(mid) <= allowed ? hi : lo) = mid;
  }
  while (alarms(hi) > allowed && hi < 1) hi = std::min(1.0, hi + 1e-3);
  return hi;
}

}  // namespace shoal::observer

namespace shoal::observer {

double CalibrateGoalRule(DetectionParams p, const sim::LeaderPlan& plan,
                         const std::function<formation::ControllerFactory(uint64_t)>& factory,
                         const std::vector<uint64_t>& seeds, int allowed) {
  auto alarms = [&](double low_fraction) {
    p.goal.low_fraction = low_fraction;
    int n = 0;
    for (uint64_t s : seeds) n += static_cast<int>(RunDetection(p, plan, factory(s), s, false).goal_alarm_ticks.size());
    return n;
  };
  // More sensitive as the fraction rises: the highest that stays within `allowed`.
  double lo = 0, hi = 0.95;
  if (alarms(hi) <= allowed) return hi;
  for (int i = 0; i < 12; ++i) {
    const double mid = 0.5 * (lo + hi);
    (alarms(mid) <= allowed ? lo : hi) = mid;
  }
  return lo;
}

}  // namespace shoal::observer

namespace shoal::observer {

void TrapParams::Validate() const {
  auto s = [](double v) { return std::to_string(v); };
  if (!(seconds > 0 && seconds <= 3600)) throw std::invalid_argument("trap: seconds = " + s(seconds) + ": expected 0 < s <= 3600");
  if (!(reach_m > 0)) throw std::invalid_argument("trap: reach_m = " + s(reach_m) + ": expected > 0");
  if (!(start_distance > reach_m))
    throw std::invalid_argument("trap: start_distance = " + s(start_distance) + ": expected more than reach_m (" + s(reach_m) + ")");
  if (!(heading_jitter_deg >= 0 && heading_jitter_deg <= 90))
    throw std::invalid_argument("trap: heading_jitter_deg = " + s(heading_jitter_deg) + ": expected 0..90");
}

TrapRun RunSourceBehind(const TrapParams& p, control::Controller& follower, uint64_t seed) {
  p.Validate();
  Rng start = Rng::Derive(seed, 0x74726170ULL, 0), ears = Rng::Derive(seed, 0x74726170ULL, 1);
  const double heading = start.Uniform(-1, 1) * p.heading_jitter_deg * M_PI / 180;
  // The follower at the origin facing +x (give or take); the leader behind it on -x.
  std::vector<sim::RobotState> robots(2);
  robots[0].pos = {-p.start_distance, 0};
  robots[1].heading = heading;
  sim::World world(p.sim, robots);
  follower.Reset();
  TrapRun run;
  run.seed = seed;
  run.min_distance = p.start_distance;
  const auto steps = static_cast<uint64_t>(std::llround(p.seconds / p.sim.dt));
  std::vector<sim::Action> act(2);
  uint64_t k = 0;
  for (; k < steps; ++k) {
    act[1] = follower.Act(world.Hear(1, 0, p.sim.sensor_noise > 0 ? &ears : nullptr));
    world.Step(act);
    const double d = sim::Distance(world.robot(0).pos, world.robot(1).pos);
    run.min_distance = std::min(run.min_distance, d);
    if (d <= p.reach_m) {
      run.escaped = true;
      ++k;
      break;
    }
  }
  run.time_s = static_cast<double>(k) * p.sim.dt;
  run.final_distance = sim::Distance(world.robot(0).pos, world.robot(1).pos);
  if (auto* o = dynamic_cast<ObservedController*>(&follower)) {
    if (o->observer()) run.counts = o->observer()->counts();
    run.observer_ticks = o->taken_over();
  }
  return run;
}

}  // namespace shoal::observer
