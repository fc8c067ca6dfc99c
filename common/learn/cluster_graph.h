// Graph-based learning (§6.3): the recent memory as a walk through a graph of
// situations. Situations are `situation_length` consecutive pairs, each as
// (L, R relative to the louder ear; I over the memory's loudest; action);
// RBF clustering (a new cluster whenever exp(-d^2) to every existing one is
// below `rbf_threshold`, 0.9 in the dissertation) makes the codebook; compressing the
// memory with it gives the order in which situations followed each other, and
// so a directed graph. Floyd-Warshall finds the shortest path from every
// situation to the goal — straight, balanced ears, intensity near the
// memory's mean (the dissertation's rule) or a cluster the user names — and the
// clusters on those paths filter the memory: windows whose action is constant
// and whose nearest cluster lies on a path become the training set of a
// non-reactive network. The graph is kept: an observer can use it later.
//
// Path steps (ours, on by default): the purposeful explorer draws a new
// action every tick when neither ear gains — just where the source has been
// passed — so the dissertation's one-action windows hold almost nothing of what
// followed a pass, and the network never learns to turn round there. The
// graph itself says which of those mixed windows led somewhere: a window on a
// path whose next situation in the memory is nearer the goal joins the set,
// labelled with the first action of that next situation — the one that began
// the step (the window's own last action labels worse: common/learn/README.md).
#pragma once

#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "common/learn/learn.h"
#include "common/memory/recent_memory.h"

namespace shoal::learn {

struct ClusterGraphParams {
  // §6.3 uses 4, at its memory's 20 Hz; at our 50 Hz, 4 pairs (80 ms) show
  // too little of a trend for the front/back ambiguity
  // (common/learn/README.md: 4, 6, 8, 12).
  int situation_length = 6;
  double rbf_threshold = 0.9;  // §6.3.1
  bool path_steps = true;      // also mixed windows the memory left along a shortest path (above); false: the dissertation's
  int stride = 4;              // windows at every stride-th position (at 1, neighbours differ by one reading)
  // Floyd-Warshall is cubic in clusters (0.7 s at 1 000 on this machine):
  // above this many, BreadthFirstToGoal finds the same distances to the goal
  // in O(n^2), its own shortest path from each cluster, and no all-pairs matrix.
  int floyd_max_clusters = 1000;
  int goal_cluster = -1;       // >= 0: the user's goal; -1: the dissertation's rule
  double goal_intensity = -1;  // > 0: the intensity the goal should have; -1: the memory's mean
  double balance = 0.05;       // |L - R| / max within this: "about equal"
  bool mirror = true;          // mirrored windows join the training set
  // How a situation codes I: 0, over the memory's loudest (the
  // dissertation's); > 0, on a log scale of this many decades below it
  // (1 + log10(I / peak) / decades, at least 0), so that quiet situations a
  // leader far away gives differ as much as loud ones do.
  double log_intensity_decades = 0;
  void Validate() const;
  bool operator==(const ClusterGraphParams&) const = default;
};

inline constexpr int kNoPath = std::numeric_limits<int>::max();

// A situation's I as the graph codes it (ClusterGraphParams::log_intensity_decades).
double CodeIntensity(double intensity, double peak, double log_decades);

// All-pairs shortest path lengths (edges of length 1; kNoPath where none)
// and the next hop on a shortest path (-1 where none).
struct ShortestPaths {
  std::vector<std::vector<int>> length;
  std::vector<std::vector<int>> next;
  std::vector<int> Path(int from, int to) const;  // empty if unreachable
};
ShortestPaths FloydWarshall(const std::vector<std::vector<int>>& adjacency);

// Distances to one goal along the graph's edges (kNoPath where none) and the
// next hop on a shortest path there: the lowest-numbered neighbour one step
// nearer (-1 at the goal or where none). A breadth-first search backwards from
// the goal; the lengths are Floyd-Warshall's, the path chosen among equally
// short ones may not be.
struct PathsToGoal {
  int goal = -1;
  std::vector<int> length, next;
  std::vector<int> Path(int from) const;  // empty if unreachable
};
PathsToGoal BreadthFirstToGoal(const std::vector<std::vector<int>>& adjacency, int goal);
// adj[a][b] = times situation b directly followed situation a.
std::vector<std::vector<int>> Adjacency(std::span<const int> cluster_indices, int clusters);

struct GraphNode {
  double left = 0, right = 0, intensity = 0;  // means over the cluster's pairs (relative L, R; I raw)
  int8_t action = 0;                          // the majority action
  bool straight_only = false;
  size_t members = 0;                         // memory situations compressed to it
  bool on_path = false, goal = false;
};

struct ClusterGraph {
  int situation_length = 0;  // the params' (set by ClusterGraphSet)
  double peak = 0;           // the memory's loudest intensity: situations' I is over it
  double log_intensity_decades = 0;  // the params' coding of I
  std::vector<std::vector<double>> codebook;  // situation vectors
  std::vector<GraphNode> nodes;
  std::vector<int> indices;                   // the compressed memory
  std::vector<int8_t> lead_actions;           // the first action of each of those situations: what led into it
  std::vector<uint64_t> first_ticks;          // ... and its first pair's tick (a gap between two is no edge an observer takes)
  std::vector<std::vector<int>> adjacency;    // counts
  std::vector<int> goals;
  ShortestPaths paths;                        // all pairs; empty above floyd_max_clusters
  std::vector<int> to_goal;                   // each cluster's shortest path length to the first goal
  std::string Json() const;                   // nodes and edges, for people and the observer
};

struct ClusterGraphStats {
  size_t situations = 0, windows = 0, windows_mixed_action = 0, windows_off_path = 0, mirrored = 0;
  size_t path_steps = 0;  // mixed windows kept because the memory left them along a shortest path
};

// Throws std::invalid_argument naming what is missing (no goal cluster, a
// goal cluster that does not exist, a memory shorter than a situation).
TrainingSet ClusterGraphSet(std::span<const memory::SensorActionPair> memory, const ClusterGraphParams& p,
                            ClusterGraph* graph = nullptr, ClusterGraphStats* stats = nullptr);

}  // namespace shoal::learn
