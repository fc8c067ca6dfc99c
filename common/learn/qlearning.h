// The Q-learning comparator (§2.3.5, figs 2.5-2.6). Unlike every memory
// learner, Q-learning learns by acting: each step of its experience is a step
// the robot physically took, which is what the comparison counts.
//
//  - QTable: states x actions, the update Q(s, a) = (1 - alpha) Q(s, a) +
//    alpha (r + gamma max_a' Q(s', a')) (alpha = 1: the dissertation's form).
//  - QStates: a follower's state, discretised: the ears' relative difference
//    (L - R) / max(L, R) in `diff_bins` bins, and the mean ear intensity in
//    `level_bins` logarithmic bins between level_lo and level_hi.
//  - QLearnOnline: a follower behind a leader on the random autopilot in the
//    simulator, epsilon-greedy; reward = the relative change of the ears'
//    intensity over a decision (clipped to [-1, 1]); decisions every
//    `decide_every` ticks, the action held in between.
//  - QPolicyController: the greedy policy of a table, as a controller.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "common/base/rng.h"
#include "common/control/controller.h"
#include "common/control/make_controller.h"
#include "common/sim/autopilot.h"
#include "common/sim/world.h"

namespace shoal::learn {

class QTable {
 public:
  QTable(int states, int actions);
  int states() const { return states_; }
  int actions() const { return actions_; }
  double& at(int s, int a) { return q_[static_cast<size_t>(s * actions_ + a)]; }
  double at(int s, int a) const { return q_[static_cast<size_t>(s * actions_ + a)]; }
  double Max(int s) const;
  int Best(int s) const;  // lowest index among ties
  void Update(int s, int a, double reward, int next, double alpha, double gamma);

 private:
  int states_, actions_;
  std::vector<double> q_;
};

struct QStates {
  int diff_bins = 7;
  int level_bins = 5;
  double level_lo = 0.05, level_hi = 5.0;  // mean-ear intensity range binned (log)
  int size() const { return diff_bins * level_bins; }
  int State(double left, double right) const;
  void Validate() const;
};

struct QLearnParams {
  QStates states;
  double alpha = 0.2, gamma = 0.9, epsilon = 0.1;
  int decide_every = 5;          // ticks
  double seconds = 100;          // of robot experience
  double turn_fraction = 1.0;    // of the body's max turn per step when turning
  double cruise_fraction = 0.8;  // of top speed
  double stop_intensity = 1.0;   // stop when this loud (as classic logic)
  double restart_distance = 15;  // m: a follower this far behind is put back (counted, not hidden)
  sim::SimParams sim;
  sim::RandomAutopilotParams leader;
  uint64_t seed = 1;
  void Validate() const;
};

struct QLearnResult {
  QTable table;
  uint64_t steps = 0, decisions = 0, restarts = 0;
  double experience_seconds = 0;
};

// `checkpoint`, if set, is called every `checkpoint_every` seconds of
// experience with the table so far (for learning curves).
QLearnResult QLearnOnline(const QLearnParams& p, const std::function<void(const QTable&, double)>& checkpoint = {},
                          double checkpoint_every = 0);

class QPolicyController final : public control::Controller {
 public:
  QPolicyController(QTable table, const QStates& states, const QLearnParams& p, const control::BodyLimits& body);
  sim::Action Act(const sim::SensorReading& r) override;
  void Reset() override { ticks_ = 0; }
  std::string name() const override { return "q-learning"; }

 private:
  QTable table_;
  QStates states_;
  QLearnParams p_;
  control::BodyLimits body_;
  uint64_t ticks_ = 0;
  int action_ = 1;
};

// Text form: "shoal-qtable 1" header, the state space and the policy
// parameters, then one row of Q values per state. Throws
// std::runtime_error naming the file and line on a bad one.
std::string FormatQTable(const QTable& t, const QLearnParams& p);

// A controller by name as control::ParseControllerSpec takes it, and also
// qtable:FILE, a Q-learning policy (made through ControllerSpec::custom:
// control knows nothing of learning). Throws std::runtime_error naming the
// file for an unreadable or bad table.
control::ControllerSpec ParseController(const std::string& text);
QTable ParseQTable(const std::string& text, const std::string& name, QLearnParams* p);

}  // namespace shoal::learn
