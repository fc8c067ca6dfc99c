// The two-lap test of §5.6 (fig 5.11): the leader drives a course, one
// follower under the controller being judged starts behind it in formation,
// and the run ends when the pair has rounded the start corner at the end of
// the last lap and heads for the next (the leader drives on straight after
// its course until the follower has re-aligned, at most run_on seconds). What is measured is what the
// dissertation plots in figs 5.12-5.20 and what it says about them:
//
//  - leader-follower distance over time: mean, max, per turn;
//  - course difference (leader heading - follower heading) over time;
//  - oscillation: reversals of the turn command (left <-> right, straights
//    between ignored) and sign reversals of the course-difference slope, each
//    counted only while |course difference| is within a few degrees of zero,
//    per minute of the run (the thick blue lines of figs 5.15-5.16, 5.20);
//  - time to re-align after each turn: from the leader rounding a corner to
//    |course difference| staying under align_deg for align_hold;
//  - lost-leader events (distance crossing lost_distance outward).
//
// Deterministic for a seed; the seed drives sensor noise and nothing else
// (explorers draw from their own generator, derived from it).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "common/control/controller.h"
#include "common/sim/autopilot.h"
#include "common/sim/world.h"

namespace shoal::evaluate {

struct EvaluationParams {
  sim::SimParams sim;
  sim::Course course;
  double start_distance = 1.5;   // m behind the leader, on its heading
  double align_deg = 10;
  double align_hold = 1.0;       // s
  double oscillation_band_deg = 5;
  // A turn command (or a course-difference change per step) smaller than this
  // fraction of the body's max turn per step is "straight" when counting
  // reversals: a continuous controller's micro-corrections are not the
  // oscillation the dissertation saw. Discrete controllers turn by whole steps.
  double reversal_deadband = 0.1;
  double lost_distance = 10;     // m
  double sample_period = 0.1;    // s between recorded samples
  double max_duration = 1800;    // s
  double run_on = 15;            // s the leader drives on after its course while the follower re-aligns
  bool record = true;            // keep time series and paths
  uint64_t seed = 1;
  void Validate() const;
};

struct TurnStats {
  double start = 0;               // s: when the leader rounded the corner
  double max_distance = 0;        // m, until the next corner
  double max_course_diff = 0;     // deg, |.|
  double realign = -1;            // s from start; -1 = never re-aligned before the next corner
};

struct EvaluationResult {
  bool completed = false;  // the leader finished the course within max_duration
  double duration = 0;     // s
  double mean_distance = 0, sd_distance = 0, max_distance = 0, final_distance = 0;
  double mean_abs_course_diff = 0, max_abs_course_diff = 0;  // deg
  int turn_reversals = 0, slope_reversals = 0;               // inside the band
  double turn_reversals_per_min = 0, slope_reversals_per_min = 0;
  double in_band_fraction = 0;  // of the run with |course diff| inside the band
  int lost_events = 0;
  std::vector<TurnStats> turns;
  double mean_realign = 0;  // s, over turns that re-aligned
  int turns_not_realigned = 0;
  std::map<std::string, double> mode_fractions;  // behavior controller only
  // Samples every sample_period (when params.record).
  std::vector<double> time, distance, course_diff;
  std::vector<sim::Vec2> leader_path, follower_path;
};

EvaluationResult Evaluate(const EvaluationParams& params, control::Controller& follower);

}  // namespace shoal::evaluate
