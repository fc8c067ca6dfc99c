// Growing a controller in the simulator by physical-style trials (§3.4-3.5):
// the fitness functions that score a network by letting it drive a follower
// behind a computer-led leader, and the GA session that grows one.
//
//  - follow: the follower starts `start_distance` behind a leader that makes
//    random speed and heading changes; score = mean centre-to-centre distance
//    over a random 180-360 steps (lower is better). A new random path per test.
//  - seek: the follower starts 5-15 m away in a random direction; score = mean
//    distance minus `seek_area_weight` x the fraction of the reachable 1-m
//    cells it covered (proximity + area covered, lower is better).
//  - follow with `sibling_pair`: a tree's view of following. Two followers,
//    both driven by the candidate, start side by side 1.5 m apart and
//    1.5 x start_distance behind the leader, and repel each other as tree
//    siblings do (formation::RepelTurn); collisions on. Score = their mean
//    distance to the leader + contact_penalty x the fraction of steps in
//    which any two robots touch. A follower grown alone rides into its leader
//    (its best spot is inside the collision radius), so two of them fight
//    over one spot behind their parent; grown in pairs they learn to share.
//
//  - follow with `keep_distance`: each step's distance d costs
//    d + too_close_weight x max(0, keep_distance - d) instead of d.
//
// The dissertation's two-robot training cannot have had collisions on (its followers
// reach 0.5 m at 1 m collision radius), so collisions are off here unless the
// caller turns them on.
#pragma once

#include <functional>
#include <span>

#include "common/control/controller.h"
#include "common/formation/formation.h"
#include "common/ga/elite_ga.h"
#include "common/nn/network.h"
#include "common/sim/autopilot.h"

namespace shoal::train {

enum class Task { kFollow, kSeek };
enum class LaneStepping { kVector, kInlineTurns, kLibmTurns };
// The instruction set of the vector lanes; kBest: the widest this CPU runs.
enum class LaneIsa { kBest, kGeneric, kAvx2, kAvx512 };

struct TaskParams {
  Task task = Task::kFollow;
  sim::SimParams sim;  // collisions: set false by default below
  sim::RandomAutopilotParams leader;
  int min_steps = 180;
  int max_steps = 360;
  double start_distance = 1.0;               // m
  // Follow, one follower: above start_distance, each test starts at a
  // distance drawn uniformly from [start_distance, start_distance_max], so
  // that the GA grows a follower that also finds a leader it has fallen
  // behind (the anytime loop asks for one when a robot has lost its leader).
  // 0: every test at start_distance, as the dissertation.
  double start_distance_max = 0;             // m
  double start_heading_jitter = M_PI / 4;    // rad, follower heading vs the bearing to the leader
  int tests = 1;                             // random tests averaged per evaluation
  double seek_min_distance = 5.0, seek_max_distance = 15.0;  // m
  double seek_area_weight = 2.0;             // m per unit coverage fraction
  bool sibling_pair = false;
  formation::TreeRepulsion repel;            // sibling_pair: how the two repel
  double contact_penalty = 0;                // sibling_pair: m per unit fraction of steps in contact
  // Follow: m added per turn reversal per second of the test, for a smoother
  // follower (the dissertation's fitness is distance alone, and its GA
  // followers chatter: a bang-bang turn costs it nothing). A reversal is the
  // turn command's sign flipping; commands within a tenth of the max turn per
  // step are straight, as the two-lap test counts them. Tested in a World:
  // such a task is not Batchable.
  double reversal_penalty = 0;
  // Follow: a distance band's lower edge (m). Each step the follower is
  // closer than this costs too_close_weight x the shortfall on top of the
  // distance, so that the best follower trails at about keep_distance
  // instead of riding on its leader: scored by distance alone it sits inside
  // the 1 m collision radius, and a line of such followers is in contact
  // most of the time. 0: the dissertation's fitness.
  double keep_distance = 0;
  double too_close_weight = 4;
  // How EvaluateNetworks steps its tests (tools/bench/README.md):
  //  - kVector (the default, the GA's fitness): follow tests across SIMD
  //    lanes (vector_lanes.h), with inline turns and an inline exp; seek
  //    tests and mixed shapes go the kInlineTurns way;
  //  - kInlineTurns: scalar lanes turning with shoal::SinCos, within 1.1
  //    units in the last place of the true sine and cosine and libm's bits
  //    for 9 in 10 headings; a last-bit difference can grow over a test, so
  //    a GA may grow another network than with libm's;
  //  - kLibmTurns: scalar lanes turning with libm's sincos, as a World does,
  //    so that the scores are a World's bit for bit (the check of the lanes'
  //    stepping).
  LaneStepping stepping = LaneStepping::kVector;
  LaneIsa lane_isa = LaneIsa::kBest;  // speed only: every set gives the same bits
  TaskParams() { sim.collisions = false; }
  void Validate() const;
};

// True when a score is the mean distance to the leader and nothing else
// (a follow task without a band, penalty or sibling pair).
bool CostIsDistance(const TaskParams& params);
// What a follow or seek score means, in words, for reports and provenance:
// "mean distance to leader, m" when CostIsDistance.
std::string CostKind(const TaskParams& params);

// One evaluation (mean over params.tests random tests); lower is better.
// EvaluateNetworks scores nets[i] with rngs[i] into scores[i], stepping
// their tests lane by lane with the world's arithmetic but no World: faster,
// and (with kLibmTurns) bit-identical to a NetworkController in
// EvaluateController; otherwise a heading may differ in the last bit and the
// difference grow over the test. Only for
// Batchable networks and tasks: reactive, raw inputs, continuous outputs,
// collisions off, no sibling pair, no reversal penalty.
bool Batchable(const nn::Network& net, const TaskParams& params);
void EvaluateNetworks(std::span<const nn::Network* const> nets, const TaskParams& params, std::span<Rng> rngs,
                      std::span<double> scores);
double EvaluateController(control::Controller& follower, const TaskParams& params, Rng& rng);
double EvaluateNetwork(const nn::Network& net, const TaskParams& params, Rng& rng);

nn::Network GenomeToNetwork(const ga::Genome& g, const nn::NetworkShape& shape);
ga::Genome NetworkToGenome(const nn::Network& net);

struct TrainParams {
  TaskParams task;
  // GA individuals handed to one fitness call, whose tests one thread steps
  // side by side; 0: the population split evenly over the pool's threads.
  // Speed only: never changes a result.
  int lanes = 0;
  ga::EliteGaParams ga;
  nn::NetworkShape shape;  // 2 inputs (ears), continuous 2 outputs
};

struct TrainResult {
  nn::Network best;
  ga::GaResult ga;
};

TrainResult GrowController(const TrainParams& params, ThreadPool& pool,
                           const std::optional<nn::Network>& seed_network = {},
                           const ga::ProgressFn& progress = {});

}  // namespace shoal::train
