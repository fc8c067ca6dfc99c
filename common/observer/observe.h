// Running a robot with its graph observer in the simulator, and the
// experiments that show what the observer is worth:
//
//  - ObservedController: a controller with an observer beside it. Every
//    reading and the action taken on it go to the observer; while the observer
//    escapes a trap, its action replaces the controller's turn.
//  - Detection: the changing-environment experiment (a follower in a line
//    whose microphone loses gain) with two rules watching the same robot,
//    the deliberator's goal-metric rule (common/anytime) and the observer's
//    surprise rate, each set to the same false-alarm rate on runs where
//    nothing changes. Which notices the fault first, and by how much?
//
// No DDS. Deterministic for the seeds given.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "common/anytime/deliberator.h"
#include "common/control/controller.h"
#include "common/formation/formation.h"
#include "common/observer/graph_observer.h"
#include "common/sim/autopilot.h"

namespace shoal::observer {

// A turn under this fraction of the body's most per step is straight in the
// pairs an observed controller keeps: a continuous follower corrects by a
// hair nearly every tick, and counted as turning it would never go straight,
// so its graph would have no goal (as evaluate's reversal_deadband, 0.1).
inline constexpr double kStraightFraction = 0.1;

class ObservedController : public control::Controller {
 public:
  // `observer` may be null (or set later): the controller alone, its pairs still kept.
  ObservedController(std::unique_ptr<control::Controller> inner, const control::BodyLimits& body, bool take_over);
  sim::Action Act(const sim::SensorReading& reading) override;
  void Reset() override;
  std::string name() const override { return inner_->name() + "+observer"; }

  void set_observer(GraphObserver* o) { observer_ = o; }
  GraphObserver* observer() const { return observer_; }
  // Every pair lived so far (tick = the number of readings before it).
  const std::vector<memory::SensorActionPair>& pairs() const { return pairs_; }
  // Called after every reading, with the observation (null until an observer is set).
  std::function<void(const memory::SensorActionPair&, const Observation*)> on_pair;
  uint64_t taken_over() const { return taken_over_; }  // ticks the escape drove

 private:
  std::unique_ptr<control::Controller> inner_;
  control::BodyLimits body_;
  bool take_over_;
  GraphObserver* observer_ = nullptr;
  std::vector<memory::SensorActionPair> pairs_;
  uint64_t taken_over_ = 0;
};

// A follower driven by its graph alone, no network and no hand-written rule:
// each tick, of the three actions, the one whose situation (the last pairs,
// and this reading with that action) lies nearest the goal on the graph; a
// tie keeps the last action, then goes straight; straight when nothing is
// located. It drives at `speed_fraction` of top speed. What its memory never
// did it cannot do, unless the observer postulated it.
class GraphController : public control::Controller {
 public:
  GraphController(GraphObserver observer, const control::BodyLimits& body, double speed_fraction = 1.0);
  sim::Action Act(const sim::SensorReading& reading) override;
  void Reset() override;
  std::string name() const override { return "graph"; }
  const GraphObserver& observer() const { return observer_; }
  uint64_t unlocated() const { return unlocated_; }  // ticks with no action located
  uint64_t on_postulated() const { return on_postulated_; }  // ticks the chosen situation was postulated

 private:
  GraphObserver observer_;
  control::BodyLimits body_;
  double speed_fraction_;
  int8_t last_ = 0;
  uint64_t tick_ = 0, unlocated_ = 0, on_postulated_ = 0;
};

struct DetectionParams {
  formation::FormationParams formation;  // its events are the fault (the no-change arm runs without them)
  int robot = 5;                         // the robot both rules watch
  // The observer is built from the robot's own memory of [memory_from_s, build_at_s).
  double memory_from_s = 30, build_at_s = 100;
  learn::ClusterGraphParams graph = DefaultGraphParams();
  ObserverParams observer;
  anytime::DeliberatorParams goal;  // its failure rule; `enabled` is forced on
  // Alarms are counted from build_at_s + this (the surprise rate's warm-up) to
  // the end, for both rules alike.
  double count_after_build_s = 6;
  void Validate() const;
};

// One run of the watched robot.
struct DetectionRun {
  uint64_t seed = 0;
  bool fault = false;
  double fault_at_s = 0;
  // Alarms in the counted window: before the fault (all of them when there is none).
  int goal_alarms_before = 0, surprise_alarms_before = 0;
  // Seconds from the fault to the first alarm after it; nullopt: none by the end.
  std::optional<double> goal_delay_s, surprise_delay_s;
  double max_surprise_before = 0;  // in the counted window, before any fault
  double max_surprise_after = 0;   // from the fault to the end
  size_t clusters = 0, postulated = 0;
  std::vector<float> surprise_rate;  // every tick from build_at_s
  size_t count_from = 0;             // index into surprise_rate where the counted window starts
  size_t fault_index = 0;            // ... and where the fault came (size() when none)
  std::vector<uint64_t> goal_alarm_ticks;
};

// Runs one seed; with `fault` false the events are dropped. The goal rule's
// alarms are counted here; the surprise rate's, for a threshold, by
// ScoreSurprise, so that one set of runs serves calibration and scoring.
DetectionRun RunDetection(const DetectionParams& p, const sim::LeaderPlan& plan,
                          const formation::ControllerFactory& make_controller, uint64_t seed, bool fault);
void ScoreSurprise(DetectionRun* run, double threshold, double dt);

// Up-crossings of `threshold` by a series (a rate that stays above counts once).
int Crossings(const std::vector<float>& series, size_t from, size_t to, double threshold);

// The lowest threshold at which the surprise rate raises at most `allowed`
// alarms over the runs (without a fault).
double CalibrateThreshold(const std::vector<DetectionRun>& quiet, int allowed);
// The goal rule's most sensitive setting, the highest low_fraction (the level
// against its reference) at which it raises at most `allowed` alarms over
// `seeds` without a fault: the same footing as the surprise threshold.
double CalibrateGoalRule(DetectionParams p, const sim::LeaderPlan& plan,
                         const std::function<formation::ControllerFactory(uint64_t)>& factory,
                         const std::vector<uint64_t>& seeds, int allowed);

// The trap of a source behind: a stationary leader straight behind the
// follower, which faces away within `heading_jitter_deg`. Its ears are nearly
// balanced, so a greedy follower (classic logic: straight when the ears
// agree) drives on away from it, every step quieter. Escaped: within
// `reach_m` of the leader before `seconds`.
struct TrapParams {
  sim::SimParams sim;
  double seconds = 60;
  double start_distance = 3;       // m
  double heading_jitter_deg = 10;  // around facing straight away
  double reach_m = 1.5;
  void Validate() const;
};

struct TrapRun {
  uint64_t seed = 0;
  bool escaped = false;
  double time_s = 0;  // to escape (the run's length when not)
  double final_distance = 0, min_distance = 0;
  ObserverCounts counts;      // of the observer, when there is one
  uint64_t observer_ticks = 0;  // ticks the observer's escape drove
};

// `follower` drives robot 1 (an ObservedController for the observer-guided
// arm); the seed draws the start and the ear noise.
TrapRun RunSourceBehind(const TrapParams& p, control::Controller& follower, uint64_t seed);

}  // namespace shoal::observer
