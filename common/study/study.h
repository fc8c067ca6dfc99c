// The experiment protocols that judge followers: one controller over many
// evaluation seeds, Table 7.1 of the dissertation measured (every learner
// from its own input, judged on the two-lap course), sample efficiency
// (robot-seconds each way of learning needs before its follower matches
// classic logic), the front/back ambiguity of learned followers, and
// whether the farm's fitted model of a robot ranks controllers as the robot
// does, and robustness (every learner on other courses and conditions). Each
// protocol is a plain function of its parameters: the command line only
// parses and renders, and a test can run a protocol small.
//
// Deterministic for its seeds: a protocol's numbers (not its wall times)
// are the same whatever the thread count.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/base/parallel.h"
#include "common/control/controller.h"
#include "common/control/make_controller.h"
#include "common/evaluate/ambiguity.h"
#include "common/evaluate/evaluate.h"
#include "common/evaluate/explore.h"
#include "common/learn/registry.h"
#include "common/learn/robot_model.h"
#include "common/train/sim_task.h"

namespace shoal::study {

// A new controller for the evaluation seed given (controllers keep state,
// so every run gets its own).
using MakeController = std::function<std::unique_ptr<control::Controller>(uint64_t seed)>;

// One controller on the two-lap test over `seeds` evaluation seeds from
// `base.seed` on.
struct SeedRuns {
  std::vector<evaluate::EvaluationResult> runs;  // per seed; only the first recorded, when asked
  int completed = 0, lost = 0, not_realigned = 0;
  bool held_all() const;  // every run completed without losing the leader
  // Medians over seeds.
  double mean_distance() const, max_distance() const, course_diff() const, turn_reversals_per_min() const,
      slope_reversals_per_min() const, duration() const;
  // Over the seeds on which some turn re-aligned: a 0 would read "at once".
  std::optional<double> realign() const;
};
SeedRuns EvaluateSeeds(const evaluate::EvaluationParams& base, int seeds, const MakeController& make,
                       bool record_first = false);

// Everything the protocols work from, as a scenario gives it.
struct StudySetup {
  evaluate::EvaluationParams eval;      // the two-lap test
  control::ControllerSettings settings; // how networks, classic logic and explorers are run
  train::TrainParams train;             // the chapter-3 GA
  // A memory: purposeful-but-random exploration around a stationary source,
  // without collisions, on eval.sim.
  std::vector<memory::SensorActionPair> Memory(double seconds, uint64_t seed) const;
  control::BodyLimits body() const;
};

// Passing the efficiency test: complete every seed without losing the
// leader, re-align after every turn, within 1.1 x the reference's mean
// distance and 1.5 x its mean course difference (the stop-when-loud rule
// alone holds the distance of any follower that keeps up).
struct Judged {
  bool ok = false;
  int completed = 0, lost = 0, not_realigned = 0;
  double mean_distance = 0, course_diff = 0;  // medians over seeds
};
struct Reference {
  double distance = 0, course_diff = 0;  // 0: no criterion (judging the reference itself)
};
Judged Judge(const evaluate::EvaluationParams& base, int seeds, const MakeController& make, const Reference& ref);

// --- Table 7.1 measured ---
struct TableParams {
  int table_seeds = 10;          // memories (or GA, teacher, Q-learning runs) per learner
  learn::LearnerParams learner;  // the memory learners' settings (default: each learner's defaults)
  std::optional<double> class_balance;  // the memory learners' GA, when not each learner's own
  std::optional<int> restarts;
  int eval_seeds = 10;           // two-lap evaluations per follower
  double memory_seconds = 100;   // each purposeful-but-random memory
  double q_seconds = 800;        // Q-learning's online experience
  std::vector<std::string> only; // these rows only (names as in the table); empty: all
  uint64_t seed = 1;
  void Validate() const;  // throws std::invalid_argument naming the field
};
struct TableRow {
  std::string learner, learning, human, physical, data;
  std::vector<double> robot_seconds, learn_wall;  // per table seed
  int followers_holding = 0, followers = 0, runs_held = 0, runs = 0;
  std::vector<double> mean_distance, max_distance, max_course_diff, turn_reversals_per_min;  // per run
};
// Rows in the order of the table: classic logic, chapter-3 GA, the
// registry's learners, Q-learning. Throws std::invalid_argument for a name
// in `only` that is no row.
std::vector<TableRow> Table71(const StudySetup& setup, const TableParams& p, ThreadPool& pool);
std::vector<std::string> Table71Rows();

// --- Robustness: every learner off the training course ---
// A condition changes the world the memory is recorded in and the follower
// is judged in (the same world for both: a robot learns where it works).
struct Condition {
  std::string name;          // "noise 6%", "left gain 0.7"
  double sensor_noise = 0.02;
  double left_gain = 1.0;
  double sensor_offset = 0.5;  // m, the ears' distance from the centre
  double loudness = 1.0;       // x every robot's source level
  sim::SimParams Apply(sim::SimParams base) const;
};
// Ear noise 0-6 %, a weak left microphone (0.6-0.8), ears nearer and
// farther from the centre, a louder world; the first is the baseline
// (2 % noise, the two-lap test's).
std::vector<Condition> RobustnessConditions();
// The built-in courses judged on, the two-lap rectangle first; and those set
// aside, never looked at while the learners were tuned.
std::vector<std::string> RobustnessCourses();
std::vector<std::string> AsideCourses();

struct RobustnessParams {
  std::vector<Condition> conditions = RobustnessConditions();
  std::vector<sim::Course> courses;  // loaded by the caller; aside ones flagged in `aside`
  std::vector<bool> aside;           // per course
  std::vector<std::string> only;     // these rows of Table 7.1; empty: all
  learn::LearnerParams learner;      // the memory learners' settings (default: each learner's defaults)
  // The memory learners' GA, when not each learner's own (learn::GrowParams).
  std::optional<double> class_balance;
  std::optional<int> restarts;
  int memories = 10;                 // per learner and condition (GA, teacher, Q-learning runs for theirs)
  int eval_seeds = 1;                // runs per follower, course and condition
  double memory_seconds = 100;
  double q_seconds = 800;
  uint64_t seed = 1;                 // first memory (and GA, teacher, Q-learning) seed
  void Validate() const;  // throws std::invalid_argument naming the field
};
// One learner, condition and course: how its followers did.
struct RobustnessCell {
  int held = 0, followers = 0;              // followers that held on every evaluation seed
  int lost_events = 0;
  std::vector<double> turn_reversals_per_min, mean_distance;  // per run
};
struct RobustnessRow {
  std::string learner;
  std::vector<std::vector<RobustnessCell>> cells;  // [condition][course]
  std::vector<std::string> failures;               // "left gain 0.7, seed 4: no training examples"
  std::vector<double> learn_wall;                  // s per follower learned
};
struct Robustness {
  std::vector<std::string> conditions, courses;
  std::vector<bool> aside;
  std::vector<RobustnessRow> rows;  // in the order of Table 7.1
};
Robustness RobustnessStudy(const StudySetup& setup, const RobustnessParams& p, ThreadPool& pool);

// --- Sample efficiency ---
struct EfficiencyParams {
  std::vector<double> budgets = {5, 10, 20, 40, 70, 100};           // memory learners: s of exploration
  std::vector<double> q_budgets = {50, 100, 200, 400, 800, 1600};   // Q-learning: s of online experience
  std::vector<int> ga_generations = {1, 2, 5, 10, 25, 50, 100, 200}; // the chapter-3 GA
  int seeds = 5;                                                    // evaluation seeds per judgement
  uint64_t seed = 1;
  void Validate() const;  // throws std::invalid_argument naming the field
};
struct CurvePoint {
  double robot_seconds = 0;
  Judged judged;
};
struct EfficiencyRow {
  std::string learner;
  std::vector<CurvePoint> curve;
  double learn_wall = 0;  // s, all budgets
  std::optional<size_t> passed_at() const;  // index of the first passing point
};
struct Efficiency {
  Reference reference;  // classic logic's
  std::vector<EfficiencyRow> rows;
};
Efficiency SampleEfficiency(const StudySetup& setup, const EfficiencyParams& p, ThreadPool& pool);

// --- Front/back ambiguity of learned followers ---
// For each seed: a memory (the explore settings given), a follower per
// learner, the ambiguity test, and the two-lap test on `eval_seeds` seeds.
struct AmbiguityStudyParams {
  uint64_t first = 1, last = 10;  // memory seeds
  std::vector<std::string> learners = learn::LearnerNames(learn::LearnerInput::kMemory);
  learn::LearnerParams learner;   // as shoal learn takes them
  std::optional<int> population, stall;  // the GA's, when not each learner's own
  uint64_t seed = 1;                      // the GA's (and sensor prediction's map), as shoal learn --seed
  int eval_seeds = 3;
};
struct AmbiguityStudyInputs {
  evaluate::ExploreParams explore;                 // seed and source motion set per memory by the caller's scenario
  control::ControllerSettings explore_settings;    // the explorer's
  evaluate::AmbiguityParams ambiguity;
  control::ControllerSettings ambiguity_settings;  // how the follower runs in the ambiguity test
  evaluate::EvaluationParams eval;
  control::ControllerSettings eval_settings;
};
struct AmbiguityRow {
  std::string learner;
  int memories = 0;
  int fast_symmetric = 0, fast_resolved = 0, slow_symmetric = 0, slow_resolved = 0;
  int two_lap_held = 0;
  std::vector<double> course_diff;  // per memory: median over its evaluation seeds
  std::vector<std::string> failures;  // "seed 4: no training examples ..."
};
std::vector<AmbiguityRow> AmbiguityStudy(const AmbiguityStudyInputs& in, const AmbiguityStudyParams& p,
                                         ThreadPool& pool);

// --- Does the farm's fitted model rank controllers as the robot does? ---
// Parker's fitness biasing: a GA on a model can only find what the robot
// needs if the model orders controllers as the robot's own runs do.
// Candidates are grown in the simulator for several left-ear gains (GA
// seeds seed, seed + 1, ...). Each is judged on the robot: the two-lap test
// with the robot's true ears (another task than the GA's: a course, not a
// random leader); and on two models, by the GA's own follow task with the
// same random tests for every candidate: the prior (matched ears) and the
// model fitted (learn::FitRobotModel) to a memory the robot recorded with its
// true ears, running the first candidate grown for matched ears (its
// controller before the fault) or, with `explore`, the purposeful-but-random
// explorer. Spearman's rank correlation of each model's scores with the
// robot's says how well it ranks.
struct ModelRankParams {
  double left_gain = 0.5, right_gain = 1.0;                      // the robot's true ears
  std::vector<double> candidate_gains = {0.35, 0.5, 0.7, 1.0, 1.4};  // left ear; 1 must be among them
  int candidates_per_gain = 2;  // GA seeds per gain
  int generations = 40;         // each candidate's GA
  int eval_seeds = 3;           // the robot's two-lap runs per candidate (median)
  int model_tests = 30;         // the follow task's random tests per candidate on each model
  double memory_seconds = 120;  // the memory the model is fitted to
  bool explore = false;
  uint64_t seed = 1;
  void Validate() const;  // throws std::invalid_argument naming the field
};
struct RankedCandidate {
  double grown_for = 0;  // left-ear gain
  uint64_t seed = 0;
  double robot = 0;      // median mean distance over the two-lap runs, m (lower is better)
  int robot_lost = 0;    // lost-leader events over those runs
  double prior = 0, fitted = 0;  // mean distance on each model's follow task, m
};
struct ModelRank {
  learn::RobotModel prior, fitted;
  std::vector<RankedCandidate> candidates;
  double rho_prior = 0, rho_fitted = 0;  // Spearman's, with the robot's scores
  // The robot's score of the candidate each model thinks best.
  double robot_of_prior_best = 0, robot_of_fitted_best = 0, robot_best = 0;
};
ModelRank RankModels(const StudySetup& setup, const ModelRankParams& p, ThreadPool& pool);
// Spearman's rank correlation (ties get their mean rank); 0 when either side
// has no spread. Throws std::invalid_argument for lengths that differ or < 2.
double Spearman(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace shoal::study
