// Several GA sessions of the chapter-3 task, and the rule that keeps one.
// Each session's winner scored best on its own random tests; they are
// compared on one common, fresh set of validation tests (same seed for
// every session), and the lowest mean cost is kept — or, when a formation
// is given, the session whose network does best in it: fewest lost leaders,
// then siblings kept apart, then the widest closest approach of two
// siblings (to a tenth of a metre, so that margins alike leave it to what
// follows), then the fewest contacts after settling, then the smallest mean
// distance.
//
// Deterministic for `seed` at any thread count.
#pragma once

#include <functional>
#include <optional>
#include <vector>

#include "common/base/parallel.h"
#include "common/formation/formation.h"
#include "common/sim/autopilot.h"
#include "common/train/sim_task.h"

namespace shoal::train {

struct SessionsParams {
  TrainParams base;       // every session's, but for the GA's seed
  int sessions = 10;
  uint64_t seed = 1;      // session s grows with seed + s
  int validation_tests = 50;
  // Choose in this formation instead of by validation.
  std::optional<formation::FormationParams> formation;
  std::optional<sim::LeaderPlan> leader;
  void Validate() const;  // throws std::invalid_argument naming the field
};

// How one session's network did in the formation.
struct FormationTrial {
  int lost_leader_events = 0;
  double sibling_min_separation = 0;  // inf: no siblings
  double mean_distance = 0;
  uint64_t contacts = 0;  // collisions after the formation settled
};

struct Sessions {
  std::vector<TrainResult> grown;        // per session
  std::vector<double> validation;        // mean cost over the validation tests, per session
  std::vector<FormationTrial> trials;    // per session, when chosen in a formation
  int chosen = 0;
  const TrainResult& best() const { return grown[static_cast<size_t>(chosen)]; }
  uint64_t chosen_seed(const SessionsParams& p) const { return p.seed + static_cast<uint64_t>(chosen); }
};

// The session with the lowest validation cost (the first on a tie).
int ChooseByValidation(const std::vector<double>& validation);
// The session that does best in the formation, by the rule above.
int ChooseInFormation(const std::vector<FormationTrial>& trials, double collision_radius);

using SessionProgressFn = std::function<void(int session, const ga::GenerationStats&)>;
Sessions GrowSessions(const SessionsParams& p, ThreadPool& pool, const SessionProgressFn& progress = {});

// Mean over sessions of each generation's best and mean (sessions that
// stalled early drop out of the later generations).
struct CurvePoint {
  double best = 0, mean = 0;
  int sessions = 0;
};
std::vector<CurvePoint> MeanCurve(const std::vector<TrainResult>& grown);

}  // namespace shoal::train
