// The cluster graph as the robot's situational memory (the dissertation's
// §7.1, future work): built from a recent memory's cluster graph
// (common/learn/cluster_graph.h), it follows the robot tick by tick and says
//
//  - where the robot is in its experience: the last `situation_length`
//    pairs, as the graph codes them, mapped to the nearest cluster, with a
//    confidence exp(-d^2); "unknown" when no cluster is near;
//  - what each action leads to: from a cluster, the clusters the memory saw
//    one situation later after that action began it;
//  - when the world stops behaving as remembered: a prediction departs when
//    the situation one situation later is near none of the predicted
//    clusters (or near nothing); the surprise rate is the share of departures,
//    smoothed over `surprise_s`, and crosses `surprise_threshold`;
//  - how far the goal is: the graph distance from here to the goal cluster;
//  - when it is stuck: for `stuck_s` no progress, the goal level fallen, and
//    either the controller's action has never led nearer the goal from here or
//    it has been the only action all along. It then follows the graph's
//    shortest path by another action (the one the memory took along each
//    edge), even through actions that lower the level for a while, until it is
//    nearer the goal on the graph or the level gains, or `escape_max_s` passes.
//
// Postulated situations (§7.1): mirror images of experienced clusters and
// edges (left and right swapped, actions negated), midpoints of experienced
// edges, and extrapolations one step on along edges into clusters the memory
// never left. Each is marked postulated and located only when no experienced
// cluster is near; the first prediction checked from it confirms it (it
// becomes experienced) or discards it (never located again). Postulated edges
// (a mirror between two experienced clusters, say) are never decided: they
// count for paths, predictions and the surprise check as the memory's own do.
//
// Sliding windows: the graph's edges join non-overlapping situations of the
// memory, but the observer checks every tick, the window ending now against
// the one that ended a situation ago, so a departure is seen within a tick of
// it showing. Ticks, never wall time: a lockstep run decides at the same ticks
// whatever the machine's speed. No DDS, no I/O; not thread-safe.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "common/learn/cluster_graph.h"
#include "common/memory/recent_memory.h"

namespace shoal::observer {

struct ObserverParams {
  // exp(-d^2) to the nearest cluster at least this: located there (the graph
  // makes a new cluster below 0.9, so every memory situation is located).
  double locate_similarity = 0.5;
  // A prediction holds when the situation that followed is this near one of
  // the predicted clusters.
  double predict_similarity = 0.5;
  double surprise_s = 2.0;          // smoothing of the surprise rate
  // Share of departing predictions: `shoal observe --study detection` sets the
  // threshold on runs without a fault (0.097 on 20 seeds: no alarm); 0.1 is that, rounded.
  double surprise_threshold = 0.1;
  // No progress, the level down by level_gain, this long (`shoal observe --study
  // traps`: 10 of 10 seeds escape at 1 s, 9 at 2 s, none at 4 s, when the
  // follower has gone too far for classic logic to find its way back).
  double stuck_s = 1.0;
  double level_gain = 0.05;         // a rise of the smoothed level by this fraction is progress
  double level_smoothing_s = 1.0;
  double escape_max_s = 8.0;        // an escape that gains nothing ends here; then stuck_s before the next
  // An escape ends when the robot is back on a gaining path: nearer the goal
  // on the graph than where it stuck, or the level (smoothed over 0.1 s) up by
  // level_gain on what it was escape_window_s ago. The slow level would miss
  // it: turning round far from a leader, the gain comes and goes in a second.
  double escape_window_s = 0.5;
  bool escape = true;               // false: report stuck, never take over
  bool mirror = true, interpolate = true, extrapolate = true;  // postulated situations
  // A postulated situation this near (exp(-d^2)) a node already there is not made.
  double postulate_spacing = 0.9;
  void Validate() const;  // throws std::invalid_argument naming the field
  bool operator==(const ObserverParams&) const = default;
};

// The observer's own graph: situations of 2 pairs (40 ms), not the
// learner's 6. Longer situations split the memory into many clusters that a
// sliding window, mixing two of them, rarely meets as the memory did:
// replaying a purposeful memory of 100 s through an observer built from it,
// 0.8 % of predictions depart at 2 pairs, 28 % at 4 and 30 % at 6
// (common/observer/README.md). Balanced within 20 % is a goal: a follower's
// own memory rarely holds its ears within the learner's 5 %. I is coded
// linearly, as the learner codes it: a follower's surprise lives in the
// detail of loud situations (a log scale lost 5 of 9 early detections); a
// trap far from the leader needs the log scale (log_intensity_decades).
learn::ClusterGraphParams DefaultGraphParams();

enum class NodeKind : uint8_t { kExperienced, kPostulated, kConfirmed, kDiscarded };
enum class Origin : uint8_t { kMemory, kMirror, kInterpolation, kExtrapolation };
const char* NodeKindName(NodeKind k);
const char* OriginName(Origin o);

struct ObserverNode {
  NodeKind kind = NodeKind::kExperienced;
  Origin origin = Origin::kMemory;
  double left = 0, right = 0, intensity = 0;  // means over the situation (L, R relative; I over the graph's peak)
  int8_t action = 0;                          // the majority action
  int to_goal = -1;                           // graph distance to the goal; -1: no path
  bool goal = false;
  uint64_t visits = 0;                        // ticks located here
  bool located() const { return kind != NodeKind::kDiscarded; }
  bool experienced() const { return kind == NodeKind::kExperienced || kind == NodeKind::kConfirmed; }
};

struct Edge {
  int to = 0;
  int8_t action = 0;  // the action that began the situation `to`
  int count = 0;      // times the memory took it (postulated: the count of the edge it was made from)
  bool postulated = false;
};

// The observer's figures after a tick.
struct Observation {
  uint64_t tick = 0;
  bool ready = false;        // a whole situation heard since the start (or Reset)
  int cluster = -1;          // -1: unknown (nothing near) or not ready
  double confidence = 0;     // exp(-d^2) to that cluster
  bool postulated = false;   // located at a postulated cluster: nothing experienced near
  bool checked = false;      // a prediction was checked this tick
  bool departed = false;     // ... and what happened was not what was predicted
  double surprise_rate = 0;  // 0..1
  bool surprised = false;    // surprise_rate > surprise_threshold
  int progress = -1;         // graph distance to the goal from here; -1 unknown
  double level = 0;          // the goal level (L + R) / 2, smoothed
  bool stuck = false;        // this tick began an escape (or would, with escape off)
  bool escaping = false;
  int8_t escape_action = 0;  // while escaping: the action along the path
};

struct ObserverCounts {
  // departed: of the checked predictions; unknown: ticks near no cluster (each
  // also a departure for the surprise rate); unpredicted: an action the memory
  // never took there (no prediction to check).
  uint64_t ticks = 0, unknown = 0, checked = 0, departed = 0, unpredicted = 0;
  uint64_t stuck = 0, escapes_gained = 0, escapes_timed_out = 0;
  uint64_t confirmed = 0, discarded = 0;
};

class GraphObserver {
 public:
  // Throws std::invalid_argument for bad parameters, dt <= 0, an empty graph,
  // or a goal no cluster has a path to.
  GraphObserver(const learn::ClusterGraph& graph, const ObserverParams& p, double dt);
  // The cluster graph of `memory` (learn::ClusterGraphSet), then the observer.
  // Throws std::invalid_argument as that does: a memory too short for two
  // situations, one with no goal cluster.
  static GraphObserver FromMemory(std::span<const memory::SensorActionPair> memory, const learn::ClusterGraphParams& gp,
                                  const ObserverParams& p, double dt);
  // The same, its error prefixed with where the memory came from ("FILE: ...").
  static GraphObserver FromMemoryOf(const std::string& where, std::span<const memory::SensorActionPair> memory,
                                    const learn::ClusterGraphParams& gp, const ObserverParams& p, double dt);

  // A pair the robot lived through: its reading and the action its
  // controller chose on it (the escape action, while escaping), in tick order.
  const Observation& Update(const memory::SensorActionPair& pair);
  const Observation& last() const { return now_; }
  // Forgets the recent pairs, the rates and the escape; keeps the graph and
  // what it confirmed or discarded.
  void Reset();

  // The clusters the memory saw a situation after `action` began it from
  // `cluster`, with their shares (summing to 1); empty when never.
  std::vector<std::pair<int, double>> Predict(int cluster, int8_t action) const;
  // Where the robot would be if `pair` came next (without taking it in): a
  // controller asks this of each action it might take. -1: unknown, or not a
  // whole situation heard yet.
  int LocateNext(const memory::SensorActionPair& pair, double* confidence = nullptr, bool* postulated = nullptr) const;
  // The nearest cluster to a situation vector (the graph's coding), or -1.
  int Locate(std::span<const double> situation, double* confidence = nullptr, bool* postulated = nullptr) const;

  const std::vector<ObserverNode>& nodes() const { return nodes_; }
  const std::vector<std::vector<Edge>>& edges() const { return out_; }
  std::span<const double> code(int cluster) const;
  int goal() const { return goal_; }
  int situation_length() const { return len_; }
  size_t experienced() const;  // nodes experienced or confirmed
  size_t postulated() const;   // still postulated
  const ObserverCounts& counts() const { return counts_; }
  const ObserverParams& params() const { return p_; }
  // Nodes (kind, origin, mean readings, goal distance) and edges by action: for plots.
  std::string Json() const;

 private:
  int AddNode(std::vector<double> code, NodeKind kind, Origin origin);
  void AddEdge(int from, int to, int8_t action, int count, bool postulated);
  void Postulate();
  void DistancesToGoal();
  // The neighbour nearest the goal by an action other than `avoid` (the one
  // that got the robot stuck), and that action; -1 if none.
  int NextHop(int from, int8_t avoid, int8_t* action) const;
  bool LedNearer(int from, int8_t action) const;  // the memory went nearer the goal after it
  double Similarity(std::span<const double> a, std::span<const double> b) const;

  ObserverParams p_;
  double dt_ = 0;
  int len_ = 0, dim_ = 0, goal_ = -1;
  double peak_ = 0, decades_ = 0;
  std::vector<double> codes_;  // nodes_.size() x dim_
  std::vector<ObserverNode> nodes_;
  std::vector<std::vector<Edge>> out_;
  // The last len_ pairs coded (ring), and where each tick of the last
  // situation was located (to check the prediction made a situation ago).
  std::vector<double> ring_;
  std::vector<int> located_;
  std::vector<double> window_;
  uint64_t seen_ = 0;
  double alpha_ = 0, level_alpha_ = 0;
  uint64_t stuck_ticks_ = 0, escape_ticks_ = 0;
  // Progress: the tick of the last gain, the best distance and level since.
  uint64_t gain_tick_ = 0, escape_start_ = 0, quiet_until_ = 0;
  int best_progress_ = -1, escape_from_ = -1;
  double best_level_ = 0, level_at_gain_ = 0;
  uint64_t action_since_ = 0;  // the tick the robot's action last changed
  uint64_t last_tick_ = 0;
  int8_t last_action_ = 0, avoid_ = 0;
  double now_rate_ = 0;  // the surprise rate
  double fast_alpha_ = 0, fast_level_ = 0;
  std::vector<double> fast_ring_;  // the fast level over the last escape_window_s
  Observation now_;
  ObserverCounts counts_;
};

}  // namespace shoal::observer
