#include "common/formation/formation.h"

#include <algorithm>
#include <cmath>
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
  SHOAL_THROW_UNLESS(settle_time >= 0, "settle_time_s: expected >= 0");
  SHOAL_THROW_UNLESS(sample_period > 0, "sample_period_s: expected > 0");
  SHOAL_THROW_UNLESS(repel.distance > 0 && repel.gain >= 0, "distance_m/gain: tree repulsion expects distance > 0, gain >= 0");
}

FormationResult RunFormation(const FormationParams& p, sim::LeaderPilot& pilot, double leader_start_heading,
                             sim::Vec2 leader_start, const ControllerFactory& make_controller) {
  p.Validate();
  const int n = p.robots;
  const Assignment assign = Assignment::For(p.kind, n);
  Rng rng = Rng::Derive(p.seed, 0x666f726dULL);  // "form"
  std::vector<sim::RobotState> start(n);
  const sim::Vec2 back{-std::cos(leader_start_heading), -std::sin(leader_start_heading)};
  for (int i = 0; i < n; ++i) {
    start[i].pos = leader_start + (i * p.start_spacing) * back;
    start[i].heading = i == 0 ? leader_start_heading
                              : leader_start_heading + rng.Uniform(-p.start_heading_jitter, p.start_heading_jitter);
  }
  sim::World world(p.sim, std::move(start));
  std::vector<std::unique_ptr<control::Controller>> controllers(n);
  for (int i = 1; i < n; ++i) controllers[i] = make_controller(i);

  const auto steps = static_cast<uint64_t>(std::llround(p.duration / p.sim.dt));
  const auto sample_every = std::max<uint64_t>(1, static_cast<uint64_t>(std::llround(p.sample_period / p.sim.dt)));
  const auto settle_steps = static_cast<uint64_t>(std::llround(p.settle_time / p.sim.dt));
  const double repel_threshold = p.sim.ambient_volume / (p.repel.distance * p.repel.distance);
  const bool noisy = p.sim.sensor_noise > 0;
  const bool tree = p.kind == Kind::kTree;

  FormationResult out;
  if (p.record) {
    out.distance.resize(n - 1);
    out.trajectory.resize(n);
  }
  std::vector<double> sum(n, 0), sum2(n, 0), mn(n, HUGE_VAL), mx(n, 0);
  std::vector<uint64_t> count(n, 0);
  std::vector<char> lost(n, 0), ever_lost(n, 0);
  std::vector<int> lost_events(n, 0);
  std::vector<sim::Action> actions(n);
  double sibling_min = HUGE_VAL;

  for (uint64_t k = 0; k < steps; ++k) {
    actions[0] = pilot.Next(world.robot(0), p.sim, rng);
    for (int i = 1; i < n; ++i) {
      sim::Action a = controllers[i]->Act(world.Hear(i, assign.leader_of[i], noisy ? &rng : nullptr));
      if (tree && p.repel.gain > 0) {
        double push = 0;
        for (int j : assign.repel[i]) {
          const sim::SensorReading s = world.Hear(i, j);
          const double level = 0.5 * (s.left + s.right);
          if (level <= repel_threshold) continue;
          const double strength = std::min(1.0, level / repel_threshold - 1.0);
          push += (s.left > s.right ? -1.0 : 1.0) * strength;  // toward the quieter ear
        }
        a.turn += std::clamp(push, -1.0, 1.0) * p.repel.gain * p.sim.max_turn_per_step();
      }
      actions[i] = a;
    }
    world.Step(actions);
    if (tree) {
      for (auto [i, j] : world.last_contacts())
        if (i > 0 && std::find(assign.repel[i].begin(), assign.repel[i].end(), j) != assign.repel[i].end())
          ++out.sibling_contacts;
    }
    const bool settled = k >= settle_steps;
    for (int i = 1; i < n; ++i) {
      const double d = sim::Distance(world.robot(i).pos, world.robot(assign.leader_of[i]).pos);
      if (settled) {
        sum[i] += d;
        sum2[i] += d * d;
        mn[i] = std::min(mn[i], d);
        mx[i] = std::max(mx[i], d);
        ++count[i];
      }
      const bool now_lost = d > p.lost_leader_distance;
      if (now_lost && !lost[i]) {
        ++lost_events[i];
        ever_lost[i] = 1;
      }
      lost[i] = now_lost;
    }
    if (tree && settled) {
      for (int i = 1; i < n; ++i)
        for (int j : assign.repel[i])
          if (j > i) sibling_min = std::min(sibling_min, sim::Distance(world.robot(i).pos, world.robot(j).pos));
    }
    if (p.record && (k % sample_every == 0 || k + 1 == steps)) {
      out.time.push_back(world.time());
      for (int i = 1; i < n; ++i)
        out.distance[i - 1].push_back(
            static_cast<float>(sim::Distance(world.robot(i).pos, world.robot(assign.leader_of[i]).pos)));
      for (int i = 0; i < n; ++i) out.trajectory[i].push_back(world.robot(i).pos);
    }
    if (pilot.finished()) {
      out.leader_finished = true;
      out.steps = k + 1;
      break;
    }
    out.steps = k + 1;
  }

  double total = 0;
  uint64_t total_count = 0;
  for (int i = 1; i < n; ++i) {
    PairStats ps;
    ps.follower = i;
    ps.leader = assign.leader_of[i];
    if (count[i] > 0) {
      ps.mean = sum[i] / static_cast<double>(count[i]);
      ps.sd = std::sqrt(std::max(0.0, sum2[i] / static_cast<double>(count[i]) - ps.mean * ps.mean));
      ps.min = mn[i];
      ps.max = mx[i];
    }
    ps.final = sim::Distance(world.robot(i).pos, world.robot(ps.leader).pos);
    ps.lost_events = lost_events[i];
    out.pairs.push_back(ps);
    total += sum[i];
    total_count += count[i];
    out.max_distance = std::max(out.max_distance, ps.max);
    out.lost_leader_events += lost_events[i];
    out.followers_ever_lost += ever_lost[i];
  }
  out.mean_distance = total_count ? total / static_cast<double>(total_count) : 0.0;
  out.collisions = world.collisions();
  out.sibling_min_separation = sibling_min;
  return out;
}

}  // namespace shoal::formation
