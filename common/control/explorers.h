// The environment explorers of §5.2: controllers that know the goal (more
// sound at both ears) but not how to reach it, used to record the recent
// memory a learner learns from. All act in the dissertation's three discrete actions
// (left, straight, right) at a cruise speed.
//
//  - random: a random action held for a random time (the computer's
//    "truly random" drive, which wanders off once past the source);
//  - pattern: a preprogrammed sequence of timed actions, looped (fig 5.2);
//  - purposeful but random: the dissertation's pseudo-code exactly. If both ears
//    gain and the quieter is within 5 % of the louder (little * 1.05 >= big),
//    go straight; else if either ear gains, keep the current action; else
//    pick left, straight or right at random.
//
// Every explorer draws from the Rng it is given, nothing else.
#pragma once

#include <string>
#include <vector>

#include "common/base/rng.h"
#include "common/control/controller.h"

namespace shoal::control {

struct ExplorerParams {
  double turn_fraction = 1.0;    // random and pattern: of the body's max turn per step, per turning step
  // Purposeful: slower, so that a robot turning while it drives can find both
  // ears gaining (the dissertation's cue to go straight). At full rate (180 deg/s) an
  // ear 0.5 m out at 45 deg swings away from a source ahead at 1.11 m/s, more
  // than the 0.9 m/s cruise brings it in: every turn looks like a loss for one
  // ear, the robot never settles on a straight approach (principle parts found
  // 40 straight examples in 5 000 pairs, on every position) and spins round
  // the source. The bound is
  // cruise / (offset * sin 45 deg * max rate) = 0.81 at the defaults.
  double purposeful_turn_fraction = 0.7;
  double cruise_fraction = 0.5;  // of top speed
  double random_min_hold = 0.5;  // s a random action is held
  double random_max_hold = 2.0;
  double equal_margin = 0.05;    // purposeful: "little * 1.05 >= big"
  int decide_every = 1;          // purposeful: ticks between decisions (the dissertation's 20 Hz = 2-3 at 50 Hz)
  // Purposeful and random: random choices of left or straight only — a robot
  // that never turns right, so its memory lacks right turns whole (the
  // dissertation's assumption 3; `shoal memory drop` cuts them out and leaves
  // holes). The pattern explorer refuses it: its pattern says which turns it
  // makes.
  bool no_right_turns = false;
  // The pattern: "S4 L1 S4 R1.5" = straight 4 s, left 1 s, ...; looped.
  std::string pattern = "S3 L0.5 S3 L0.5 S6 L0.5 S6 L0.5 S9 L0.5 S9 L0.5";  // an expanding square at 180 deg/s
  void Validate() const;
};

struct PatternStep {
  int8_t action;   // -1 left, 0 straight, +1 right
  double seconds;
};
// Throws std::invalid_argument naming the bad step.
std::vector<PatternStep> ParsePattern(const std::string& text);

// Common to the three: a discrete action and how it moves the body.
class Explorer : public Controller {
 public:
  int8_t current() const { return current_; }

 protected:
  // turn_fraction: the caller's own, from the validated p.
  Explorer(const ExplorerParams& p, const BodyLimits& body, Rng rng, double turn_fraction);
  sim::Action Do(int8_t action);
  ExplorerParams p_;
  double turn_fraction_;
  BodyLimits body_;
  Rng rng_;
  int8_t current_ = 0;
};

class RandomExplorer final : public Explorer {
 public:
  RandomExplorer(const ExplorerParams& p, const BodyLimits& body, double dt, Rng rng);
  sim::Action Act(const sim::SensorReading& reading) override;
  void Reset() override { left_ = 0; }
  std::string name() const override { return "random"; }

 private:
  double dt_;
  int left_ = 0;  // ticks the current action is still held
};

class PatternExplorer final : public Explorer {
 public:
  PatternExplorer(const ExplorerParams& p, const BodyLimits& body, double dt, Rng rng);
  sim::Action Act(const sim::SensorReading& reading) override;
  void Reset() override { step_ = 0, left_ = -1; }
  std::string name() const override { return "pattern"; }

 private:
  std::vector<PatternStep> steps_;
  double dt_;
  size_t step_ = 0;
  int left_ = -1;
};

class PurposefulRandomExplorer final : public Explorer {
 public:
  PurposefulRandomExplorer(const ExplorerParams& p, const BodyLimits& body, Rng rng);
  sim::Action Act(const sim::SensorReading& reading) override;
  void Reset() override { l0_ = r0_ = 0, current_ = 0, ticks_ = 0; }
  std::string name() const override { return "purposeful"; }

 private:
  double l0_ = 0, r0_ = 0;
  uint64_t ticks_ = 0;
};

}  // namespace shoal::control
