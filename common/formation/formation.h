// Line and tree formations (§3.3): who follows whom, where the robots start,
// and a run of N robots for T simulated seconds with statistics of how well
// the formation held.
//
//  - line: robot i follows i - 1; robot 0 is the leader.
//  - tree: robot i follows i / 2 (integer division), and every robot is
//    repelled by *all* robots on its own level of the tree (the seed's version
//    missed some sibling pairs, e.g. 5-6; here no pair is skipped). Levels:
//    {1}, {2, 3}, {4..7}, ... A robot hears its siblings in their own bands
//    and turns toward the quieter ear when one is louder than a robot at rest
//    would be at `repel_distance`.
//
// Robots start on a line behind the leader, `start_spacing` apart, with random
// headings (the seed's "random directions"), and must find their leaders.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "common/control/controller.h"
#include "common/sim/autopilot.h"
#include "common/sim/world.h"

namespace shoal::formation {

enum class Kind { kLine, kTree };
const char* KindName(Kind k);

struct Assignment {
  std::vector<int> leader_of;           // -1 for the formation leader
  std::vector<std::vector<int>> repel;  // robots each robot keeps away from
  static Assignment Line(int robots);
  static Assignment Tree(int robots);
  static Assignment For(Kind k, int robots) { return k == Kind::kLine ? Line(robots) : Tree(robots); }
};

struct TreeRepulsion {
  double distance = 3.0;  // m
  double gain = 1.0;      // fraction of the max turn per step at full strength
};

struct FormationParams {
  Kind kind = Kind::kLine;
  int robots = 10;
  double duration = 60.0;  // s of simulated time
  sim::SimParams sim;
  double start_spacing = 1.0;             // m
  double start_heading_jitter = M_PI;     // rad around the leader's heading
  double lost_leader_distance = 10.0;     // m
  double settle_time = 30.0;              // s excluded from the "held" statistics
  double sample_period = 0.2;             // s between recorded samples
  bool record = true;                     // keep time series and trajectories
  TreeRepulsion repel;
  uint64_t seed = 1;
  void Validate() const;
};

struct PairStats {
  int follower = 0, leader = 0;
  double mean = 0, sd = 0, min = 0, max = 0;  // after settle_time
  double final = 0;
  int lost_events = 0;
};

struct FormationResult {
  // Sampled series (when params.record): time [s], distance[f][k] of follower
  // f to its leader, trajectory[r][k] of robot r.
  std::vector<double> time;
  std::vector<std::vector<float>> distance;
  std::vector<std::vector<sim::Vec2>> trajectory;

  std::vector<PairStats> pairs;  // one per follower
  double mean_distance = 0, max_distance = 0;  // over followers, after settle_time
  int lost_leader_events = 0;    // follower crossing lost_leader_distance outward
  int followers_ever_lost = 0;
  uint64_t collisions = 0;
  uint64_t sibling_contacts = 0;         // tree: contacts between robots on one level
  double sibling_min_separation = 0;     // tree: closest pair on one level after settle_time (inf if none)
  uint64_t steps = 0;
  bool leader_finished = false;          // a finite course completed before duration
};

using ControllerFactory = std::function<std::unique_ptr<control::Controller>(int robot)>;

// Runs the formation. Deterministic for params.seed.
FormationResult RunFormation(const FormationParams& params, sim::LeaderPilot& pilot,
                             double leader_start_heading, sim::Vec2 leader_start,
                             const ControllerFactory& make_controller);

}  // namespace shoal::formation
