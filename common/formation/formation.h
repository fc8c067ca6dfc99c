// Line and tree formations (§3.3): who follows whom, where the robots start,
// and a run of N robots for T simulated seconds with statistics of how well
// the formation held.
//
//  - line: robot i follows i - 1; robot 0 is the leader.
//  - tree: robot i follows i / 2 (integer division), and every robot is
//    repelled by *all* robots on its own level of the tree (the dissertation's
//    version missed some sibling pairs, e.g. 5-6; here no pair is skipped). Levels:
//    {1}, {2, 3}, {4..7}, ... A robot hears its siblings in their own bands;
//    one louder than a robot at rest would be at `repel.distance` turns it
//    away, in proportion to how much louder that sibling is in one ear than
//    in the other. A sibling straight ahead or behind (equal ears) gives no
//    push: turning on a tie sends the robot off at random, and with two ears
//    that cannot tell front from back that loses the parent.
//
// Robots start on a line behind the leader, `start_spacing` apart, with random
// headings (the dissertation's "random directions"), and must find their leaders.
#pragma once

#include <functional>
#include <cmath>
#include <memory>
#include <span>
#include <optional>
#include <string>
#include <vector>

#include "common/control/controller.h"
#include "common/sim/autopilot.h"
#include "common/sim/sensor_model.h"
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
  double distance = 3.0;      // m
  double gain = 1.6;          // of the max turn per step, at full strength and all to one side
  double bearing_gain = 1.5;  // how fast the push grows with the ears' difference (L - R) / (L + R)
  // Yielding: a sibling closer than yield_distance (by its level) and heard
  // as a tie — |L - R| / (L + R) below yield_tie, dead ahead or behind, where
  // the push is nil — slows the robot in proportion to how much louder it is.
  double yield_distance = 0;  // m; 0: never yield
  double yield_tie = 0.3;
  void Validate() const;
};

// A scripted change of the world (formation { events { } }): from tick
// round(at_s / dt) on, robot `robot`'s ears have these gains (unset: kept),
// and every ear has this multiplicative noise (unset: kept; a noisier world).
struct WorldEvent {
  double at_s = 0;
  int robot = 0;
  std::optional<double> left_gain, right_gain;
  std::optional<double> sensor_noise;
  bool operator==(const WorldEvent&) const = default;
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
  bool trace_losses = true;               // a LossEvent per lost-leader event (off: the simulator's cost alone)
  TreeRepulsion repel;
  uint64_t seed = 1;
  // Unset: the world's analytic ears. Set: e.g. the acoustic rendering mode
  // (common/acoustics), made for the formation's assignment.
  sim::SensorModelFactory ears;
  std::vector<WorldEvent> events;  // in time order
  void Validate() const;
};

// Applies the events due at tick k (before its readings); returns a line per
// event applied, for logs.
std::vector<std::string> ApplyEvents(const std::vector<WorldEvent>& events, uint64_t k, sim::World& world);

struct PairStats {
  int follower = 0, leader = 0;
  double mean = 0, sd = 0, min = 0, max = 0;  // after settle_time
  double final = 0;
  int lost_events = 0;
};

// A lost-leader event traced back to when the follower last had its leader
// near (within 0.3 x lost_leader_distance: 3 m at the default; the poses of
// the last sample period, at most 0.2 s before it left): where the leader
// was then, as the follower's ears place it, and what it had done in the 5 s
// before. A follower lost again before it comes near again is traced to the
// same time. The ears are omnidirectional, so a leader and its mirror
// image across the line through the two ears give the same pair of readings
// exactly: one behind that line sounds as one in front does.
struct LossEvent {
  int follower = 0, leader = 0;
  double lost_at_s = 0;
  double near_at_s = -1;         // -1: never near since the start (the fields below then mean nothing)
  double bearing_deg = 0;        // from the midpoint of the follower's ears; 0 ahead, + to the left
  bool behind = false;           // behind the line through the follower's ears
  double leader_turned_deg = 0;  // the leader's turning in the 5 s before (|change of heading| summed every 0.2 s)
  double closest_m = 0;          // the two's closest approach in those 5 s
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
  uint64_t collisions_settled = 0;       // of those, after settle_time
  uint64_t sibling_contacts = 0;         // tree: contacts between robots on one level
  double sibling_min_separation = 0;     // tree: closest pair on one level after settle_time (inf if none)
  uint64_t steps = 0;
  bool leader_finished = false;          // a finite course completed before duration
  std::vector<LossEvent> losses;         // one per lost-leader event, in the order they happened
  // Followers near their leader (as LossEvent has it) after settle_time,
  // counted once a sample period, and of those, with the leader behind the
  // follower's ears: the base rate to read the losses' `behind` against.
  uint64_t near_samples = 0, near_samples_behind = 0;
};

using ControllerFactory = std::function<std::unique_ptr<control::Controller>(int robot)>;
using StepHook = std::function<void(const sim::World& world)>;

// The pieces of a run that a distributed run (services/world, services/robot,
// services/console) shares with RunFormation, so that both give the same
// poses tick for tick. Each random consumer has its own stream of the seed.
std::vector<sim::RobotState> StartPoses(const FormationParams& params, double leader_start_heading,
                                        sim::Vec2 leader_start);
Rng PilotRng(uint64_t seed);  // the leader's autopilot
Rng EarRng(uint64_t seed);    // sensor noise, drawn robot by robot in id order
// Intensity above which a sibling is too close: what a robot at rest sounds
// like from params.repel.distance.
double RepelLevel(const FormationParams& params);
double RepelLevel(const sim::SimParams& sim, const TreeRepulsion& repel);
// Extra turn (rad) away from siblings heard louder than `level`: each pushes
// by strength (0..1, how much louder than `level`) x clamp(bearing_gain x
// (L - R) / (L + R), -1, 1) toward the quieter side; the sum is clamped to
// +/-1 and scaled by gain x max_turn.
double RepelTurn(std::span<const sim::SensorReading> siblings, double level, const TreeRepulsion& repel,
                 double max_turn);
// Intensity above which a sibling heard as a tie makes the robot yield (what
// a robot at rest sounds like from repel.yield_distance); 0 when off.
double YieldLevel(const sim::SimParams& sim, const TreeRepulsion& repel);
// Factor (0..1) for the robot's speed: 1 - the largest strength (0..1, how
// much louder than `level`) of a sibling heard as a tie. Without it a robot
// catching up drives into a sibling dead ahead, which no turn pushes away.
double YieldSpeed(std::span<const sim::SensorReading> siblings, double level, const TreeRepulsion& repel);

// Formation statistics, fed the world after every step.
class FormationObserver {
 public:
  FormationObserver(const FormationParams& params, Assignment assignment);
  // After step k (0-based) of the world.
  void Observe(const sim::World& world, uint64_t k);
  FormationResult Finish(const sim::World& world, bool leader_finished);

 private:
  FormationParams p_;
  Assignment a_;
  uint64_t sample_every_, settle_steps_, steps_ = 0;
  FormationResult out_;
  std::vector<double> sum_, sum2_, mn_, mx_;
  std::vector<uint64_t> count_;
  uint64_t collisions_unsettled_ = 0;  // the world's count at the last step before settle_time
  std::vector<char> lost_, ever_lost_;
  std::vector<int> lost_events_;
  double sibling_min_ = HUGE_VAL;
  // Tracing losses back (LossEvent): per sample period a ring of each
  // robot's heading and each follower's closest approach, long enough for
  // the 5 s window; the poses at each follower's last tick near.
  struct Near {
    uint64_t k = 0;
    sim::RobotState follower;
    sim::Vec2 leader;
  };
  void TraceNear(const sim::World& world, uint64_t k, int i, double d, bool settled);
  // The follower's heading as a unit vector, and the leader from the
  // midpoint of its ears: behind their line when the two point apart.
  struct Seen {
    sim::Vec2 ahead, to;
  };
  Seen SeenFrom(const Near& n) const;
  double near_distance_;
  size_t ring_;
  std::vector<double> heading_ring_, closest_ring_;  // [slot * robots + robot]: a tick writes one run
  std::vector<char> near_;
  std::vector<Near> near_state_;
  std::vector<LossEvent> last_near_;  // filled as a follower leaves its leader's side
};

// One line per robot per tick: "tick id x y heading speed", full precision.
// In-process and distributed runs write the same trace for the same seed.
void AppendTrace(const sim::World& world, std::string* out);

// Runs the formation. Deterministic for params.seed. `after_step`, if set, is
// called after every world step.
FormationResult RunFormation(const FormationParams& params, sim::LeaderPilot& pilot,
                             double leader_start_heading, sim::Vec2 leader_start,
                             const ControllerFactory& make_controller, const StepHook& after_step = {});

}  // namespace shoal::formation
