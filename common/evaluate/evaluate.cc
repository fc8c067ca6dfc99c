#include "common/evaluate/evaluate.h"

#include <algorithm>
#include <cmath>

#include "common/base/check.h"
#include "common/base/rng.h"
#include "common/control/behavior.h"

namespace shoal::evaluate {
namespace {

constexpr double kDeg = 180.0 / M_PI;

}  // namespace

void EvaluationParams::Validate() const {
  sim.Validate();
  course.Validate();
  SHOAL_THROW_UNLESS(start_distance > 0, "start_distance_m: expected > 0");
  SHOAL_THROW_UNLESS(align_deg > 0 && align_deg < 180, "align_deg: expected 0 < deg < 180");
  SHOAL_THROW_UNLESS(align_hold >= 0, "align_hold_s: expected >= 0");
  SHOAL_THROW_UNLESS(oscillation_band_deg > 0 && oscillation_band_deg < 90, "oscillation_band_deg: expected 0 < deg < 90");
  SHOAL_THROW_UNLESS(lost_distance > 0, "lost_leader_distance_m: expected > 0");
  SHOAL_THROW_UNLESS(sample_period > 0, "sample_period_s: expected > 0");
  SHOAL_THROW_UNLESS(max_duration > 0, "max_minutes: expected > 0");
  SHOAL_THROW_UNLESS(run_on >= 0, "run_on_s: expected >= 0");
  SHOAL_THROW_UNLESS(reversal_deadband >= 0 && reversal_deadband < 1, "reversal_deadband: expected [0, 1)");
}

EvaluationResult Evaluate(const EvaluationParams& p, control::Controller& follower) {
  p.Validate();
  follower.Reset();
  sim::CourseAutopilot pilot(p.course, /*loop=*/false);
  const double h0 = p.course.start_heading();
  std::vector<sim::RobotState> start(2);
  start[0].pos = p.course.waypoints[0];
  start[0].heading = h0;
  start[1].pos = start[0].pos - p.start_distance * sim::Vec2{std::cos(h0), std::sin(h0)};
  start[1].heading = h0;
  sim::World world(p.sim, start);
  Rng pilot_rng = Rng::Derive(p.seed, 0x70696c6fULL);
  Rng ear_rng = Rng::Derive(p.seed, 0x65617273ULL);
  const bool noisy = p.sim.sensor_noise > 0;

  EvaluationResult out;
  const auto max_steps = static_cast<uint64_t>(std::llround(p.max_duration / p.sim.dt));
  const auto sample_every = std::max<uint64_t>(1, static_cast<uint64_t>(std::llround(p.sample_period / p.sim.dt)));
  const auto hold_steps = static_cast<uint64_t>(std::llround(p.align_hold / p.sim.dt));
  double sum = 0, sum2 = 0, sum_cd = 0;
  uint64_t n = 0, in_band = 0;
  int last_turn_sign = 0, last_slope_sign = 0;
  double last_cd = 0;
  bool lost = false;
  int rounded = 0;
  uint64_t aligned_since = 0;
  bool aligned_run = false;
  std::vector<sim::Action> acts(2);
  const double deadband = std::max(1e-12, p.reversal_deadband * p.sim.max_turn_per_step());
  const double deadband_deg = deadband * kDeg;

  // The dissertation ends the test when the *pair* has rounded the start corner and
  // heads for the next: once the leader's course is done it drives straight
  // on until the follower has re-aligned after the last turn (or run_on ends).
  const auto run_on_steps = static_cast<uint64_t>(std::llround(p.run_on / p.sim.dt));
  uint64_t finished_at = 0;
  for (uint64_t k = 0; k < max_steps; ++k) {
    if (pilot.finished()) {
      if (finished_at == 0) finished_at = k;
      if (k - finished_at >= run_on_steps || (!out.turns.empty() && out.turns.back().realign >= 0)) break;
      acts[0] = {0.0, p.course.final_speed()};
    } else {
      acts[0] = pilot.Next(world.robot(0), p.sim, pilot_rng);
    }
    acts[1] = follower.Act(world.Hear(1, 0, noisy ? &ear_rng : nullptr));
    world.Step(acts);
    const double t = world.time();
    const double d = sim::Distance(world.robot(0).pos, world.robot(1).pos);
    const double cd = sim::WrapAngle(world.robot(0).heading - world.robot(1).heading) * kDeg;
    const bool band = std::abs(cd) < p.oscillation_band_deg;
    sum += d;
    sum2 += d * d;
    sum_cd += std::abs(cd);
    ++n;
    out.max_distance = std::max(out.max_distance, d);
    out.max_abs_course_diff = std::max(out.max_abs_course_diff, std::abs(cd));
    if (band) ++in_band;

    const int turn_sign = acts[1].turn > deadband ? 1 : acts[1].turn < -deadband ? -1 : 0;
    if (turn_sign != 0) {
      if (last_turn_sign != 0 && turn_sign != last_turn_sign && band) ++out.turn_reversals;
      last_turn_sign = turn_sign;
    }
    if (k > 0) {
      const double slope = cd - last_cd;
      const int slope_sign = slope > deadband_deg ? 1 : slope < -deadband_deg ? -1 : 0;
      if (slope_sign != 0) {
        if (last_slope_sign != 0 && slope_sign != last_slope_sign && band) ++out.slope_reversals;
        last_slope_sign = slope_sign;
      }
    }
    last_cd = cd;

    const bool now_lost = d > p.lost_distance;
    if (now_lost && !lost) ++out.lost_events;
    lost = now_lost;

    if (pilot.waypoints_rounded() > rounded) {
      rounded = pilot.waypoints_rounded();
      out.turns.push_back({t, d, std::abs(cd), -1});
      aligned_run = false;
    } else if (!out.turns.empty()) {
      TurnStats& turn = out.turns.back();
      turn.max_distance = std::max(turn.max_distance, d);
      turn.max_course_diff = std::max(turn.max_course_diff, std::abs(cd));
      if (turn.realign < 0) {
        // Aligned only once the leader has itself come out of the turn.
        if (std::abs(cd) < p.align_deg && std::abs(acts[0].turn) < 1e-9) {
          if (!aligned_run) aligned_run = true, aligned_since = k;
          // Step k ends at (k + 1) dt; the hold counts steps aligned, this one included.
          if (k + 1 - aligned_since >= hold_steps)
            turn.realign = static_cast<double>(aligned_since + 1) * p.sim.dt - turn.start;
        } else {
          aligned_run = false;
        }
      }
    }

    if (p.record && (k % sample_every == 0)) {
      out.time.push_back(t);
      out.distance.push_back(d);
      out.course_diff.push_back(cd);
      out.leader_path.push_back(world.robot(0).pos);
      out.follower_path.push_back(world.robot(1).pos);
    }
  }
  out.completed = pilot.finished();
  out.duration = world.time();
  if (n > 0) {
    out.mean_distance = sum / static_cast<double>(n);
    out.sd_distance = std::sqrt(std::max(0.0, sum2 / static_cast<double>(n) - out.mean_distance * out.mean_distance));
    out.mean_abs_course_diff = sum_cd / static_cast<double>(n);
    out.in_band_fraction = static_cast<double>(in_band) / static_cast<double>(n);
  }
  out.final_distance = sim::Distance(world.robot(0).pos, world.robot(1).pos);
  const double minutes = out.duration / 60.0;
  if (minutes > 0) {
    out.turn_reversals_per_min = out.turn_reversals / minutes;
    out.slope_reversals_per_min = out.slope_reversals / minutes;
  }
  double realign_sum = 0;
  int realigned = 0;
  for (const auto& turn : out.turns) {
    if (turn.realign >= 0) realign_sum += turn.realign, ++realigned;
    else ++out.turns_not_realigned;
  }
  out.mean_realign = realigned ? realign_sum / realigned : 0;
  if (auto* b = dynamic_cast<control::BehaviorController*>(&follower)) {
    const uint64_t* m = b->ticks_in_mode();
    const double total = static_cast<double>(m[0] + m[1] + m[2]);
    if (total > 0)
      for (int i = 0; i < 3; ++i)
        out.mode_fractions[control::BehaviorController::ModeName(static_cast<control::BehaviorController::Mode>(i))] =
            static_cast<double>(m[i]) / total;
  }
  return out;
}

}  // namespace shoal::evaluate
