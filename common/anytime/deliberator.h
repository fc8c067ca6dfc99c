// The robot's deliberator in the punctuated anytime loop (the dissertation's
// §2.3.2 and §7, fig 7.1): a robot keeps working with the controller it has,
// notices from its own ears when it stops reaching its goal, records what it
// lives through, asks for a better controller (from the learning farm, or
// onboard when the farm does not answer) while it goes on working, and runs
// what it gets on probation: kept when the goal metric is not worse, rolled
// back otherwise.
//
// Everything here counts ticks of the robot's readings, never wall time, so a
// lockstep run makes the same decisions at the same ticks whatever the
// machine's speed. No DDS, no I/O: the robot service (services/robot) carries
// out the steps it returns.
//
//   waiting ──reading──▶ watching ──noticed──▶ recording ──record_s──▶ asking
//                          ▲  ▲                                 farm_timeout_s│
//                          │  └──kept / rolled back── probation ◀──applied──┤
//                          │                                                ▼
//                          └──────────────failed (nothing learned)──── learning onboard
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace shoal::anytime {

// The goal metric: the leader band's level at the two ears, (L + R) / 2,
// smoothed over `smoothing_s`, and its trend (per s) over `trend_s`.
struct GoalParams {
  double smoothing_s = 2.0;
  double trend_s = 5.0;
  bool operator==(const GoalParams&) const = default;
};

class GoalMetric {
 public:
  GoalMetric(const GoalParams& p, double dt);
  void Add(double left, double right);
  double level() const { return level_; }
  double trend() const { return trend_; }  // level change per s, smoothed
  uint64_t samples() const { return samples_; }

 private:
  double alpha_, trend_alpha_, dt_;
  double level_ = 0, trend_ = 0;
  uint64_t samples_ = 0;
};

struct DeliberatorParams {
  bool enabled = false;  // off: the robot only watches and reports
  GoalParams goal{.smoothing_s = 1.0, .trend_s = 5.0};
  // Goal failure: the level below `low_level`, or below `low_fraction` of
  // its reference (its mean over `reference_s` while all was well), for
  // `low_s`; or below `lost_level` (the leader lost) for `lost_s`. Levels
  // are the band's intensity: about 1.75 / d^2 for a leader d m away
  // cruising at 1.5 m/s, so 0.3 of the level is the leader 1.8 times as far.
  // Measured (10 robots, 10 min, healthy line): 0.5 of the reference for 1 s
  // raised 22 false alarms, 0.3 none; a fouled ear (0.3 gain) is noticed
  // 2.5 s after the fault at 0.3.
  double low_level = 0.08;
  double low_fraction = 0.3;
  double reference_s = 30.0;
  double low_s = 1.0;
  double lost_level = 0.02;
  double lost_s = 1.0;
  double warmup_s = 10.0;  // of readings before anything is noticed: the formation forming
  double record_s = 20.0;  // recorded after noticing, before asking
  bool explore = false;    // record with the purposeful-but-random explorer instead of the controller
  double farm_timeout_s = 30.0;  // asked, no controller: learn onboard
  bool onboard_fallback = true;  // false: go back to watching instead
  double probation_s = 20.0;
  // Kept when the probation's mean level is at least (1 - tolerance) x the
  // mean of the `probation_s` before the switch; rolled back at once if the
  // leader is lost (the lost rule above) or the level stays below
  // low_fraction x that mean for low_s, both only when the robot was not
  // failing at the switch (its level at least low_level and low_fraction x
  // that mean): a controller that takes over a failing robot is judged on
  // its whole probation.
  double probation_tolerance = 0.05;
  double settle_s = 10.0;  // after keeping or rolling back, watch this long before noticing again
  // ga-sim fits the controller a robot runs by default (the chapter-3
  // follower: continuous outputs); the memory learners grow winner-take-all
  // networks, which a robot takes only if it runs one already.
  std::string learner = "ga-sim";            // asked of the farm
  std::string learner_parameters;            // "key=value ..." for the farm's learner
  std::string onboard_learner = "ga-sim";    // cheap: it runs on the robot
  std::string onboard_parameters = "population=20 generations=50";
  // How the robot carries the steps out (services/robot):
  double lockstep_delay_s = 5.0;  // lockstep: the farm's controller takes effect this long after asking
  double upload_retry_s = 1.0;    // a request no worker acknowledged is sent again this often
  double hold_ack_s = 3.0;        // lockstep: held at the promised tick, no acknowledgement this long: learn onboard
  double hold_max_s = 600.0;      // lockstep: a tick is never held longer than this (wall s)
  bool operator==(const DeliberatorParams&) const = default;
  // Throws std::invalid_argument naming the field and the range expected.
  void Validate() const;
};

enum class Phase { kWaiting, kWatching, kRecording, kAsking, kLearningOnboard, kProbation };
const char* PhaseName(Phase p);

// What the robot must do after a reading (at most one thing per reading).
enum class Step {
  kNone,
  kNoticed,       // goal failure: start recording (switch to the explorer if `explore`)
  kAsk,           // recording done: upload the memory since record_start_tick() and ask
  kLearnOnboard,  // the farm did not answer in time: learn from the same memory here
  kKeep,          // probation passed
  kRollBack,      // probation failed: restore the previous controller
  kGaveUp,        // asked, no answer in farm_timeout_s and no onboard fallback: watching again
};
const char* StepName(Step s);

class Deliberator {
 public:
  // Throws std::invalid_argument for bad parameters or dt <= 0.
  Deliberator(const DeliberatorParams& p, double dt);

  // Every answered reading, in tick order.
  Step OnReading(uint64_t tick, double left, double right);
  // The robot uploaded and asked (after kAsk).
  void Asked(uint64_t tick);
  // A new controller now runs, replacing another (probation follows) or
  // replacing none (nothing to roll back to: straight to watching). Its
  // baseline is the level since the failure was noticed when it answers the
  // deliberator's own request (what the old controller achieved there), else
  // the last probation_s (the early rules: DeliberatorParams::probation_tolerance).
  void Applied(uint64_t tick, bool had_previous);
  // The request failed or onboard learning gave nothing: back to watching.
  // Only while asking or learning onboard; otherwise (a probation under way
  // for a controller that came another way) nothing changes.
  void GaveUp(uint64_t tick);
  // Another rule noticed something wrong (the graph observer's surprise,
  // common/observer): taken as a goal failure is, kNoticed, but only while
  // watching past the warm-up and the settling; otherwise kNone and nothing
  // changes. The recording starts at `tick`. Enabled or not as OnReading is.
  Step Notice(uint64_t tick, const std::string& reason);
  // A new world (its ticks start again): everything forgotten but the parameters.
  void Reset();
  // Started onboard learning (after kLearnOnboard).
  void LearningOnboard(uint64_t tick);

  Phase phase() const { return phase_; }
  const GoalMetric& goal() const { return goal_; }
  const DeliberatorParams& params() const { return p_; }
  uint64_t record_start_tick() const { return record_start_; }
  double baseline() const { return baseline_; }          // of the probation under way
  double reference() const { return reference_; }        // the level while all was well
  double probation_level() const { return probation_mean_; }  // its mean so far
  std::string last_reason() const { return reason_; }    // why the last step, for the log

 private:
  uint64_t Ticks(double s) const;
  bool Failing(uint64_t tick) const;

  DeliberatorParams p_;
  double dt_;
  GoalMetric goal_;
  Phase phase_ = Phase::kWaiting;
  uint64_t since_ = 0, quiet_until_ = 0;
  bool started_ = false;
  uint64_t low_since_ = UINT64_MAX, lost_since_ = UINT64_MAX;
  double reference_ = 0, reference_alpha_ = 0;
  bool have_reference_ = false;
  uint64_t record_start_ = 0;
  // The level over the last probation_s (a ring), the baseline of the next probation.
  std::vector<double> recent_;
  size_t recent_next_ = 0, recent_size_ = 0;
  double recent_sum_ = 0;
  double baseline_ = 0, probation_sum_ = 0, probation_mean_ = 0, level_at_switch_ = 0;
  uint64_t worse_since_ = UINT64_MAX;
  double failing_sum_ = 0;  // levels since record_start_, while a request is under way
  uint64_t failing_n_ = 0;
  uint64_t probation_n_ = 0;
  std::string reason_;
};

}  // namespace shoal::anytime
