#include "common/formation/formation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "common/base/check.h"

namespace shoal::formation {

const char* KindName(Kind k) { return k == Kind::kLine ? "line" : "tree"; }

Assignment Assignment::Line(int robots) {
  Assignment a;
  a.leader_of.resize(robots);
  a.repel.resize(robots);
  for (int i = 0; i < robots; ++i) a.leader_of[i] = i - 1;
  return a;
}

Assignment Assignment::Tree(int robots) {
  Assignment a;
  a.leader_of.resize(robots);
  a.repel.resize(robots);
  a.leader_of[0] = -1;
  for (int i = 1; i < robots; ++i) a.leader_of[i] = i / 2;
  // Level L holds ids [2^L, 2^(L+1)); every pair on a level repels.
  for (int lo = 1; lo < robots; lo *= 2) {
    const int hi = std::min(robots, 2 * lo);
    for (int i = lo; i < hi; ++i)
      for (int j = lo; j < hi; ++j)
        if (i != j) a.repel[i].push_back(j);
  }
  return a;
}

void FormationParams::Validate() const {
  sim.Validate();
  SHOAL_THROW_UNLESS(robots >= 2, "robots = " + std::to_string(robots) + ": expected >= 2 (a leader and a follower)");
  SHOAL_THROW_UNLESS(std::isfinite(duration) && duration > 0, "minutes: expected > 0");
  SHOAL_THROW_UNLESS(start_spacing > 0, "start_spacing_m: expected > 0");
  SHOAL_THROW_UNLESS(start_heading_jitter >= 0 && start_heading_jitter <= M_PI, "start_heading_jitter_deg: expected 0..180");
  SHOAL_THROW_UNLESS(lost_leader_distance > 0, "lost_leader_distance_m: expected > 0");
  SHOAL_THROW_UNLESS(settle_time >= 0, "settle_s: expected >= 0");
  SHOAL_THROW_UNLESS(sample_period > 0, "sample_period_s: expected > 0");
  repel.Validate();
  double last = 0;
  for (const WorldEvent& e : events) {
    SHOAL_THROW_UNLESS(std::isfinite(e.at_s) && e.at_s >= last,
                       "events: at_s = " + std::to_string(e.at_s) + ": expected >= 0 and in time order");
    last = e.at_s;
    SHOAL_THROW_UNLESS(!(e.left_gain || e.right_gain) || (e.robot >= 1 && e.robot < robots),
                       "events: robot = " + std::to_string(e.robot) + ": expected a follower, 1.." + std::to_string(robots - 1));
    for (const auto& g : {e.left_gain, e.right_gain})
      SHOAL_THROW_UNLESS(!g || (std::isfinite(*g) && *g >= 0), "events: gain = " + std::to_string(g.value_or(0)) + ": expected >= 0");
    SHOAL_THROW_UNLESS(!e.sensor_noise || (*e.sensor_noise >= 0 && *e.sensor_noise < 1),
                       "events: sensor_noise = " + std::to_string(e.sensor_noise.value_or(0)) + ": expected 0 <= noise < 1");
    SHOAL_THROW_UNLESS(e.left_gain || e.right_gain || e.sensor_noise, "events: expected left_gain, right_gain or sensor_noise");
  }
  SHOAL_THROW_UNLESS(events.empty() || !ears, "events: the acoustic rendering mode takes no events (the analytic ears only)");
}

std::vector<std::string> ApplyEvents(const std::vector<WorldEvent>& events, uint64_t k, sim::World& world) {
  std::vector<std::string> applied;
  const double dt = world.params().dt;
  for (const WorldEvent& e : events) {
    if (static_cast<uint64_t>(std::llround(e.at_s / dt)) != k) continue;
    if (e.sensor_noise) {
      world.set_sensor_noise(*e.sensor_noise);
      applied.push_back("tick " + std::to_string(k) + ": every ear's noise now " + std::to_string(*e.sensor_noise));
    }
    if (!e.left_gain && !e.right_gain) continue;
    const double l = e.left_gain.value_or(world.left_gain(e.robot)), r = e.right_gain.value_or(world.right_gain(e.robot));
    world.set_ear_gains(e.robot, l, r);
    applied.push_back("tick " + std::to_string(k) + ": robot " + std::to_string(e.robot) + "'s ear gains now " +
                      std::to_string(l) + " left, " + std::to_string(r) + " right");
  }
  return applied;
}

void TreeRepulsion::Validate() const {
  // Each message starts with its field, so that the config error points at it.
  SHOAL_THROW_UNLESS(std::isfinite(distance) && distance > 0,
                     "distance_m = " + std::to_string(distance) + ": expected a repulsion distance > 0");
  SHOAL_THROW_UNLESS(std::isfinite(gain) && gain >= 0, "gain = " + std::to_string(gain) + ": expected a repulsion gain >= 0");
  SHOAL_THROW_UNLESS(std::isfinite(bearing_gain) && bearing_gain > 0,
                     "bearing_gain = " + std::to_string(bearing_gain) + ": expected bearing_gain > 0");
  SHOAL_THROW_UNLESS(std::isfinite(yield_distance) && yield_distance >= 0,
                     "yield_distance_m = " + std::to_string(yield_distance) + ": expected >= 0 (0: never yield)");
  SHOAL_THROW_UNLESS(yield_tie > 0 && yield_tie <= 1, "yield_tie = " + std::to_string(yield_tie) + ": expected 0 < yield_tie <= 1");
}

std::vector<sim::RobotState> StartPoses(const FormationParams& p, double leader_start_heading,
                                        sim::Vec2 leader_start) {
  Rng rng = Rng::Derive(p.seed, 0x666f726dULL);  // "form"
  std::vector<sim::RobotState> start(p.robots);
  const sim::Vec2 back{-std::cos(leader_start_heading), -std::sin(leader_start_heading)};
  for (int i = 0; i < p.robots; ++i) {
    start[i].pos = leader_start + (i * p.start_spacing) * back;
    start[i].heading = i == 0 ? leader_start_heading
                              : leader_start_heading + rng.Uniform(-p.start_heading_jitter, p.start_heading_jitter);
  }
  return start;
}

Rng PilotRng(uint64_t seed) { return Rng::Derive(seed, 0x70696c6fULL); }  // "pilo"
Rng EarRng(uint64_t seed) { return Rng::Derive(seed, 0x65617273ULL); }    // "ears"

double RepelLevel(const FormationParams& p) { return RepelLevel(p.sim, p.repel); }

double RepelLevel(const sim::SimParams& sim, const TreeRepulsion& repel) {
  return sim.ambient_volume / (repel.distance * repel.distance);
}

double RepelTurn(std::span<const sim::SensorReading> siblings, double level, const TreeRepulsion& repel,
                 double max_turn) {
  if (repel.gain <= 0) return 0;
  double push = 0;
  for (const sim::SensorReading& s : siblings) {
    const double heard = 0.5 * (s.left + s.right);
    if (heard <= level) continue;
    const double strength = std::min(1.0, heard / level - 1.0);
    push -= std::clamp(repel.bearing_gain * (s.left - s.right) / (s.left + s.right), -1.0, 1.0) * strength;
  }
  return std::clamp(push, -1.0, 1.0) * repel.gain * max_turn;
}

double YieldLevel(const sim::SimParams& sim, const TreeRepulsion& repel) {
  return repel.yield_distance > 0 ? sim.ambient_volume / (repel.yield_distance * repel.yield_distance) : 0;
}

double YieldSpeed(std::span<const sim::SensorReading> siblings, double level, const TreeRepulsion& repel) {
  if (level <= 0) return 1;
  double brake = 0;
  for (const sim::SensorReading& s : siblings) {
    const double heard = 0.5 * (s.left + s.right);
    if (heard <= level || std::abs(s.left - s.right) >= repel.yield_tie * (s.left + s.right)) continue;
    brake = std::max(brake, std::min(1.0, heard / level - 1.0));
  }
  return 1.0 - brake;
}

namespace {
constexpr double kLossWindowS = 5;  // LossEvent's window before the follower left its leader's side
}  // namespace

FormationObserver::FormationObserver(const FormationParams& p, Assignment a)
    : p_(p),
      a_(std::move(a)),
      sample_every_(std::max<uint64_t>(1, static_cast<uint64_t>(std::llround(p.sample_period / p.sim.dt)))),
      settle_steps_(static_cast<uint64_t>(std::llround(p.settle_time / p.sim.dt))) {
  const int n = p.robots;
  if (p.record) {
    out_.distance.resize(n - 1);
    out_.trajectory.resize(n);
  }
  sum_.assign(n, 0);
  sum2_.assign(n, 0);
  mn_.assign(n, HUGE_VAL);
  mx_.assign(n, 0);
  count_.assign(n, 0);
  lost_.assign(n, 0);
  ever_lost_.assign(n, 0);
  lost_events_.assign(n, 0);
  near_distance_ = 0.3 * p.lost_leader_distance;
  ring_ = static_cast<size_t>(std::ceil(kLossWindowS / (static_cast<double>(sample_every_) * p.sim.dt))) + 1;
  if (!p.trace_losses) return;  // 10 000 robots' rings are megabytes
  heading_ring_.assign(ring_ * n, 0);
  closest_ring_.assign(ring_ * n, HUGE_VAL);
  near_.assign(n, 0);
  near_state_.resize(n);
  last_near_.resize(n);
}

// Per tick only the closest approach; the poses and the base rate once a
// sample period, and the bearing, the ears' line and the leader's turning
// only as the follower leaves its leader's side: a formation of 10 000
// robots pays little for being traced.
void FormationObserver::TraceNear(const sim::World& world, uint64_t k, int i, double d, bool settled) {
  const size_t robots = static_cast<size_t>(p_.robots), slot = (k / sample_every_) % ring_;
  double& closest = closest_ring_[slot * robots + i];
  closest = k % sample_every_ == 0 ? d : std::min(closest, d);
  const int l = a_.leader_of[i];
  if (d <= near_distance_) {
    // The poses as it comes near and once a sample period after: where the
    // leader was at most 0.2 s before the follower left its side.
    if (k % sample_every_ == 0 || !near_[i]) {
      Near& n = near_state_[i];
      n.k = k;
      n.follower = world.robot(i);
      n.leader = world.robot(l).pos;
      if (settled && k % sample_every_ == 0) {
        ++out_.near_samples;
        const Seen seen = SeenFrom(n);
      out_.near_samples_behind += Dot(seen.ahead, seen.to) < 0;
      }
    }
    near_[i] = 1;
    return;
  }
  if (!near_[i]) return;
  near_[i] = 0;
  const Near& n = near_state_[i];
  LossEvent& e = last_near_[i];
  e.follower = i;
  e.leader = l;
  e.near_at_s = static_cast<double>(n.k + 1) * p_.sim.dt;
  const Seen seen = SeenFrom(n);
  e.bearing_deg = std::atan2(seen.ahead.x * seen.to.y - seen.ahead.y * seen.to.x, Dot(seen.ahead, seen.to)) * 180 / M_PI;
  e.behind = Dot(seen.ahead, seen.to) < 0;
  // The leader's heading once a sample period over the window, to now.
  double turned = 0, h = heading_ring_[(slot + 1) % ring_ * robots + l];
  for (size_t b = 2; b <= ring_ + 1; ++b) {  // the oldest sample, the newer ones, then this tick's heading
    const double next = b == ring_ + 1 ? world.robot(l).heading : heading_ring_[(slot + b) % ring_ * robots + l];
    turned += std::abs(std::remainder(next - h, 2 * M_PI));
    h = next;
  }
  e.leader_turned_deg = turned * 180 / M_PI;
  e.closest_m = HUGE_VAL;
  for (size_t b = 0; b < ring_; ++b) e.closest_m = std::min(e.closest_m, closest_ring_[b * robots + i]);
}

FormationObserver::Seen FormationObserver::SeenFrom(const Near& n) const {
  const sim::Vec2 ahead{std::cos(n.follower.heading), std::sin(n.follower.heading)};
  const sim::Vec2 ears = n.follower.pos + p_.sim.sensor_offset * std::cos(p_.sim.sensor_angle) * ahead;
  return {ahead, n.leader - ears};
}

void FormationObserver::Observe(const sim::World& world, uint64_t k) {
  const int n = p_.robots;
  const bool tree = p_.kind == Kind::kTree;
  const auto total_steps = static_cast<uint64_t>(std::llround(p_.duration / p_.sim.dt));
  if (tree) {
    for (auto [i, j] : world.last_contacts())
      if (i > 0 && std::find(a_.repel[i].begin(), a_.repel[i].end(), j) != a_.repel[i].end())
        ++out_.sibling_contacts;
  }
  const bool settled = k >= settle_steps_;
  if (!settled) collisions_unsettled_ = world.collisions();
  if (p_.trace_losses && k % sample_every_ == 0) {
    const size_t slot = (k / sample_every_) % ring_;
    for (int r = 0; r < n; ++r)
      for (size_t b = k == 0 ? 0 : slot; b < (k == 0 ? ring_ : slot + 1); ++b)  // the first fills the window
        heading_ring_[b * static_cast<size_t>(n) + r] = world.robot(r).heading;
  }
  for (int i = 1; i < n; ++i) {
    const double d = sim::Distance(world.robot(i).pos, world.robot(a_.leader_of[i]).pos);
    if (p_.trace_losses) TraceNear(world, k, i, d, settled);
    if (settled) {
      sum_[i] += d;
      sum2_[i] += d * d;
      mn_[i] = std::min(mn_[i], d);
      mx_[i] = std::max(mx_[i], d);
      ++count_[i];
    }
    const bool now_lost = d > p_.lost_leader_distance;
    if (now_lost && !lost_[i]) {
      ++lost_events_[i];
      ever_lost_[i] = 1;
      if (p_.trace_losses) {
        LossEvent e = last_near_[i];
        e.follower = i;
        e.leader = a_.leader_of[i];
        e.lost_at_s = static_cast<double>(k + 1) * p_.sim.dt;
        out_.losses.push_back(e);
      }
    }
    lost_[i] = now_lost;
  }
  if (tree && settled) {
    for (int i = 1; i < n; ++i)
      for (int j : a_.repel[i])
        if (j > i) sibling_min_ = std::min(sibling_min_, sim::Distance(world.robot(i).pos, world.robot(j).pos));
  }
  if (p_.record && (k % sample_every_ == 0 || k + 1 == total_steps)) {
    out_.time.push_back(world.time());
    for (int i = 1; i < n; ++i)
      out_.distance[i - 1].push_back(
          static_cast<float>(sim::Distance(world.robot(i).pos, world.robot(a_.leader_of[i]).pos)));
    for (int i = 0; i < n; ++i) out_.trajectory[i].push_back(world.robot(i).pos);
  }
  steps_ = k + 1;
}

FormationResult FormationObserver::Finish(const sim::World& world, bool leader_finished) {
  FormationResult out = out_;
  out.steps = steps_;
  out.leader_finished = leader_finished;
  double total = 0;
  uint64_t total_count = 0;
  for (int i = 1; i < p_.robots; ++i) {
    PairStats ps;
    ps.follower = i;
    ps.leader = a_.leader_of[i];
    if (count_[i] > 0) {
      ps.mean = sum_[i] / static_cast<double>(count_[i]);
      ps.sd = std::sqrt(std::max(0.0, sum2_[i] / static_cast<double>(count_[i]) - ps.mean * ps.mean));
      ps.min = mn_[i];
      ps.max = mx_[i];
    }
    ps.final = sim::Distance(world.robot(i).pos, world.robot(ps.leader).pos);
    ps.lost_events = lost_events_[i];
    out.pairs.push_back(ps);
    total += sum_[i];
    total_count += count_[i];
    out.max_distance = std::max(out.max_distance, ps.max);
    out.lost_leader_events += lost_events_[i];
    out.followers_ever_lost += ever_lost_[i];
  }
  out.mean_distance = total_count ? total / static_cast<double>(total_count) : 0.0;
  out.collisions = world.collisions();
  out.collisions_settled = out.collisions - collisions_unsettled_;
  out.sibling_min_separation = sibling_min_;
  return out;
}

void AppendTrace(const sim::World& world, std::string* out) {
  char line[160];
  for (int i = 0; i < world.size(); ++i) {
    const sim::RobotState& r = world.robot(i);
    const int len = std::snprintf(line, sizeof line, "%llu %d %.17g %.17g %.17g %.17g\n",
                                  static_cast<unsigned long long>(world.tick()), i, r.pos.x, r.pos.y, r.heading, r.speed);
    out->append(line, static_cast<size_t>(len));
  }
}

FormationResult RunFormation(const FormationParams& p, sim::LeaderPilot& pilot, double leader_start_heading,
                             sim::Vec2 leader_start, const ControllerFactory& make_controller,
                             const StepHook& after_step) {
  p.Validate();
  const int n = p.robots;
  const Assignment assign = Assignment::For(p.kind, n);
  sim::World world(p.sim, StartPoses(p, leader_start_heading, leader_start));
  Rng pilot_rng = PilotRng(p.seed);
  Rng ear_rng = EarRng(p.seed);
  std::vector<std::unique_ptr<control::Controller>> controllers(n);
  for (int i = 1; i < n; ++i) controllers[i] = make_controller(i);

  const auto steps = static_cast<uint64_t>(std::llround(p.duration / p.sim.dt));
  const double repel_level = RepelLevel(p), yield_level = YieldLevel(p.sim, p.repel);
  const bool tree = p.kind == Kind::kTree;
  FormationObserver observer(p, assign);
  std::vector<sim::Action> actions(n);
  std::vector<sim::SensorReading> siblings;
  bool finished = false;
  const std::unique_ptr<sim::SensorModel> ears = p.ears ? p.ears(assign.leader_of) : nullptr;
  auto hear = [&](int i, int j, Rng* rng) { return ears ? ears->Hear(world, i, j, rng) : world.Hear(i, j, rng); };

  for (uint64_t k = 0; k < steps && !finished; ++k) {
    if (!p.events.empty()) ApplyEvents(p.events, k, world);
    const bool noisy = world.params().sensor_noise > 0;  // as the world service draws: an event may change it
    actions[0] = pilot.Next(world.robot(0), p.sim, pilot_rng);
    if (ears) ears->Listen(world);
    for (int i = 1; i < n; ++i) {
      sim::Action a = controllers[i]->Act(hear(i, assign.leader_of[i], noisy ? &ear_rng : nullptr));
      if (tree) {
        siblings.clear();
        for (int j : assign.repel[i]) siblings.push_back(hear(i, j, noisy ? &ear_rng : nullptr));
        a.turn += RepelTurn(siblings, repel_level, p.repel, p.sim.max_turn_per_step());
        a.speed *= YieldSpeed(siblings, yield_level, p.repel);
      }
      actions[i] = a;
    }
    world.Step(actions);
    observer.Observe(world, k);
    if (after_step) after_step(world);
    finished = pilot.finished();
  }
  return observer.Finish(world, finished);
}

}  // namespace shoal::formation
