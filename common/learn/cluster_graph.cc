#include "common/learn/cluster_graph.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/base/check.h"

namespace shoal::learn {
namespace {

constexpr int kFeatures = 4;  // L, R, I, A per pair

// The situation of pairs [at, at + len) as a vector.
void Situation(std::span<const memory::SensorActionPair> m, size_t at, int len, double peak, double decades,
               std::vector<double>* v) {
  v->clear();
  for (size_t t = at; t < at + static_cast<size_t>(len); ++t) {
    const double big = std::max(m[t].left, m[t].right);
    v->push_back(big > 0 ? m[t].left / big : 0);
    v->push_back(big > 0 ? m[t].right / big : 0);
    v->push_back(CodeIntensity(m[t].intensity, peak, decades));
    v->push_back(m[t].action);
  }
}

double Distance2(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0;
  for (size_t i = 0; i < a.size(); ++i) d += (a[i] - b[i]) * (a[i] - b[i]);
  return d;
}

int Nearest(const std::vector<std::vector<double>>& codebook, const std::vector<double>& v, double* d2 = nullptr) {
  int best = -1;
  double bd = HUGE_VAL;
  for (size_t c = 0; c < codebook.size(); ++c) {
    const double d = Distance2(codebook[c], v);
    if (d < bd) bd = d, best = static_cast<int>(c);
  }
  if (d2) *d2 = bd;
  return best;
}

}  // namespace

double CodeIntensity(double intensity, double peak, double decades) {
  if (!(peak > 0)) return 0;
  if (decades <= 0) return intensity / peak;
  return intensity > 0 ? std::max(0.0, 1 + std::log10(intensity / peak) / decades) : 0;
}

void ClusterGraphParams::Validate() const {
  SHOAL_THROW_UNLESS(situation_length >= 1 && situation_length <= 64,
                     "situation_length = " + std::to_string(situation_length) + ": expected 1..64 pairs");
  SHOAL_THROW_UNLESS(rbf_threshold > 0 && rbf_threshold < 1,
                     "rbf_threshold = " + std::to_string(rbf_threshold) + ": expected 0 < threshold < 1");
  SHOAL_THROW_UNLESS(balance >= 0 && balance < 1, "balance: expected [0, 1)");
  SHOAL_THROW_UNLESS(stride >= 1, "stride = " + std::to_string(stride) + ": expected >= 1");
  SHOAL_THROW_UNLESS(goal_cluster >= -1, "goal_cluster = " + std::to_string(goal_cluster) +
                                           ": expected a cluster index >= 0 (or -1: the dissertation's rule)");
  SHOAL_THROW_UNLESS(goal_intensity == -1 || (std::isfinite(goal_intensity) && goal_intensity > 0),
                     "goal_intensity = " + std::to_string(goal_intensity) + ": expected > 0 (or -1: the memory's mean)");
  SHOAL_THROW_UNLESS(log_intensity_decades == 0 || (log_intensity_decades > 0 && log_intensity_decades <= 20),
                     "log_intensity_decades = " + std::to_string(log_intensity_decades) +
                         ": expected 0 (linear) or 0 < decades <= 20");
  SHOAL_THROW_UNLESS(floyd_max_clusters >= 0,
                     "floyd_max_clusters = " + std::to_string(floyd_max_clusters) + ": expected >= 0");
}

std::vector<int> ShortestPaths::Path(int from, int to) const {
  std::vector<int> p;
  if (length[static_cast<size_t>(from)][static_cast<size_t>(to)] == kNoPath) return p;
  p.push_back(from);
  while (from != to) {
    from = next[static_cast<size_t>(from)][static_cast<size_t>(to)];
    p.push_back(from);
  }
  return p;
}

ShortestPaths FloydWarshall(const std::vector<std::vector<int>>& adj) {
  const size_t n = adj.size();
  ShortestPaths s;
  s.length.assign(n, std::vector<int>(n, kNoPath));
  s.next.assign(n, std::vector<int>(n, -1));
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = 0; j < n; ++j) {
      // No edge is infinitely far: the dissertation's m[i][j] = adj[i][j] only works read that way.
      if (i == j) s.length[i][j] = 0, s.next[i][j] = static_cast<int>(j);
      else if (adj[i][j] > 0) s.length[i][j] = 1, s.next[i][j] = static_cast<int>(j);
    }
  }
  for (size_t k = 0; k < n; ++k)
    for (size_t i = 0; i < n; ++i) {
      if (s.length[i][k] == kNoPath) continue;
      for (size_t j = 0; j < n; ++j) {
        if (s.length[k][j] == kNoPath) continue;
        const int via = s.length[i][k] + s.length[k][j];
        if (via < s.length[i][j]) s.length[i][j] = via, s.next[i][j] = s.next[i][k];
      }
    }
  return s;
}

std::vector<int> PathsToGoal::Path(int from) const {
  std::vector<int> p;
  if (length[static_cast<size_t>(from)] == kNoPath) return p;
  p.push_back(from);
  while (from != goal) {
    from = next[static_cast<size_t>(from)];
    p.push_back(from);
  }
  return p;
}

PathsToGoal BreadthFirstToGoal(const std::vector<std::vector<int>>& adj, int goal) {
  const size_t n = adj.size();
  SHOAL_THROW_UNLESS(goal >= 0 && static_cast<size_t>(goal) < n, "BreadthFirstToGoal: goal outside the graph");
  std::vector<std::vector<int>> into(n);  // into[b]: every a with an edge a -> b
  for (size_t a = 0; a < n; ++a)
    for (size_t b = 0; b < n; ++b)
      if (adj[a][b] > 0 && a != b) into[b].push_back(static_cast<int>(a));
  PathsToGoal s;
  s.goal = goal;
  s.length.assign(n, kNoPath);
  s.next.assign(n, -1);
  std::vector<int> queue{goal};
  s.length[static_cast<size_t>(goal)] = 0;
  for (size_t q = 0; q < queue.size(); ++q) {
    const int b = queue[q];
    for (int a : into[static_cast<size_t>(b)]) {
      auto& la = s.length[static_cast<size_t>(a)];
      if (la != kNoPath) continue;
      la = s.length[static_cast<size_t>(b)] + 1;
      queue.push_back(a);
    }
  }
  for (size_t a = 0; a < n; ++a) {
    if (s.length[a] == kNoPath || static_cast<int>(a) == goal) continue;
    for (size_t b = 0; b < n && s.next[a] < 0; ++b)
      if (adj[a][b] > 0 && s.length[b] != kNoPath && s.length[b] + 1 == s.length[a]) s.next[a] = static_cast<int>(b);
  }
  return s;
}

std::vector<std::vector<int>> Adjacency(std::span<const int> idx, int clusters) {
  std::vector<std::vector<int>> adj(static_cast<size_t>(clusters), std::vector<int>(static_cast<size_t>(clusters), 0));
  for (size_t j = 1; j < idx.size(); ++j) ++adj[static_cast<size_t>(idx[j - 1])][static_cast<size_t>(idx[j])];
  return adj;
}

TrainingSet ClusterGraphSet(std::span<const memory::SensorActionPair> m, const ClusterGraphParams& p, ClusterGraph* out,
                            ClusterGraphStats* stats) {
  p.Validate();
  const auto len = static_cast<size_t>(p.situation_length);
  SHOAL_THROW_UNLESS(m.size() >= 2 * len, "memory has " + std::to_string(m.size()) +
                                              " pairs; the cluster graph needs at least two situations of " +
                                              std::to_string(len));
  double peak = 0, mean_i = 0;
  for (const auto& q : m) peak = std::max(peak, q.intensity), mean_i += q.intensity;
  mean_i /= static_cast<double>(m.size());
  ClusterGraph g;
  g.situation_length = p.situation_length;
  g.peak = peak;
  g.log_intensity_decades = p.log_intensity_decades;
  // RBF clustering over consecutive, non-overlapping situations (§6.3.1).
  std::vector<double> v;
  const double new_cluster_d2 = -std::log(p.rbf_threshold);  // exp(-d^2) < threshold  <=>  d^2 > -ln threshold
  for (size_t at = 0; at + len <= m.size(); at += len) {
    Situation(m, at, p.situation_length, peak, p.log_intensity_decades, &v);
    double d2 = HUGE_VAL;
    if (!g.codebook.empty()) Nearest(g.codebook, v, &d2);
    if (g.codebook.empty() || d2 > new_cluster_d2) g.codebook.push_back(v);
  }
  // Compression: the memory as a sequence of cluster indices.
  for (size_t at = 0; at + len <= m.size(); at += len) {
    Situation(m, at, p.situation_length, peak, p.log_intensity_decades, &v);
    g.indices.push_back(Nearest(g.codebook, v));
    g.lead_actions.push_back(m[at].action);
    g.first_ticks.push_back(m[at].tick);
  }
  const int n = static_cast<int>(g.codebook.size());
  g.adjacency = Adjacency(g.indices, n);
  g.nodes.resize(static_cast<size_t>(n));
  for (size_t c = 0; c < g.nodes.size(); ++c) {
    GraphNode& node = g.nodes[c];
    const auto& code = g.codebook[c];
    int votes[3] = {0, 0, 0};
    for (size_t t = 0; t < len; ++t) {
      node.left += code[t * kFeatures] / static_cast<double>(len);
      node.right += code[t * kFeatures + 1] / static_cast<double>(len);
      const double coded = code[t * kFeatures + 2];
      // Back to the memory's units: the mean of the raw intensities the code stands for.
      node.intensity += (p.log_intensity_decades > 0 ? peak * std::pow(10.0, (coded - 1) * p.log_intensity_decades)
                                                     : coded * peak) /
                        static_cast<double>(len);
      ++votes[static_cast<int>(code[t * kFeatures + 3]) + 1];
    }
    node.action = static_cast<int8_t>(std::max_element(votes, votes + 3) - votes - 1);
    node.straight_only = votes[1] == static_cast<int>(len);
  }
  for (int idx : g.indices) ++g.nodes[static_cast<size_t>(idx)].members;
  // The goal: the user's, or straight and balanced with the intensity nearest the target.
  if (p.goal_cluster >= 0) {
    SHOAL_THROW_UNLESS(p.goal_cluster < n, "goal cluster " + std::to_string(p.goal_cluster) + " does not exist: the graph has " +
                                               std::to_string(n) + " clusters (0.." + std::to_string(n - 1) + ")");
    g.goals.push_back(p.goal_cluster);
  } else {
    const double target = p.goal_intensity > 0 ? p.goal_intensity : mean_i;
    // Straight throughout, as the dissertation asks; a memory at 50 Hz rarely holds
    // one action for a whole situation near the goal, so failing that, mostly
    // straight.
    int best = -1;
    for (int pass = 0; pass < 2 && best < 0; ++pass) {
      double best_gap = HUGE_VAL;
      for (int c = 0; c < n; ++c) {
        const GraphNode& node = g.nodes[static_cast<size_t>(c)];
        const double big = std::max(node.left, node.right);
        const bool straight = pass == 0 ? node.straight_only : node.action == 0;
        if (!straight || big <= 0 || std::abs(node.left - node.right) / big > p.balance) continue;
        const double gap = std::abs(std::log(std::max(node.intensity, 1e-300) / target));
        if (gap < best_gap) best_gap = gap, best = c;
      }
    }
    SHOAL_THROW_UNLESS(best >= 0, "no goal cluster: the memory has no situation going straight with balanced ears; "
                                  "explore longer or name one with --goal-cluster");
    g.goals.push_back(best);
  }
  for (int goal : g.goals) g.nodes[static_cast<size_t>(goal)].goal = true;
  const bool floyd = n <= p.floyd_max_clusters;
  if (floyd) g.paths = FloydWarshall(g.adjacency);
  // Clusters on a shortest path to the goal from every situation quieter than it.
  const double goal_i = g.nodes[static_cast<size_t>(g.goals.front())].intensity;
  for (int goal : g.goals) {
    PathsToGoal bfs;
    if (!floyd) bfs = BreadthFirstToGoal(g.adjacency, goal);
    if (goal == g.goals.front()) {
      if (!floyd) g.to_goal = bfs.length;
      else
        for (const auto& row : g.paths.length) g.to_goal.push_back(row[static_cast<size_t>(goal)]);
    }
    for (int c = 0; c < n; ++c) {
      if (g.nodes[static_cast<size_t>(c)].intensity > goal_i && !g.nodes[static_cast<size_t>(c)].goal) continue;
      for (int node : floyd ? g.paths.Path(c, goal) : bfs.Path(c)) g.nodes[static_cast<size_t>(node)].on_path = true;
    }
  }
  // The filter (§6.3.2): every window of one action whose nearest cluster is
  // on a path; with path steps, also a mixed one the memory left along a
  // shortest path.
  TrainingSet set;
  set.history = p.situation_length;
  set.reading_size = 3;
  ClusterGraphStats st;
  st.situations = g.indices.size();
  auto to_goal = [&](int c) { return g.to_goal[static_cast<size_t>(c)]; };
  auto unbroken = [&](size_t from, size_t pairs) { return m[from + pairs - 1].tick - m[from].tick == pairs - 1; };
  for (size_t at = 0; at + len <= m.size(); at += static_cast<size_t>(p.stride)) {
    ++st.windows;
    bool same = unbroken(at, len);
    for (size_t t = at + 1; t < at + len && same; ++t) same = m[t].action == m[at].action;
    const bool may_step = !same && p.path_steps && at + 2 * len <= m.size() && unbroken(at, 2 * len);
    if (!same && !may_step) {
      ++st.windows_mixed_action;
      continue;
    }
    Situation(m, at, p.situation_length, peak, p.log_intensity_decades, &v);
    const int here = Nearest(g.codebook, v);
    if (!g.nodes[static_cast<size_t>(here)].on_path) {
      ++st.windows_off_path;
      continue;
    }
    if (!same) {
      Situation(m, at + len, p.situation_length, peak, p.log_intensity_decades, &v);
      const int there = Nearest(g.codebook, v);
      // Nearer the goal than here: the memory took the graph's way out.
      if (to_goal(here) == kNoPath || to_goal(there) >= to_goal(here)) {
        ++st.windows_mixed_action;
        continue;
      }
      ++st.path_steps;
    }
    TrainingExample e;
    for (size_t t = at; t < at + len; ++t) {
      e.window.push_back(m[t].left);
      e.window.push_back(m[t].right);
      e.window.push_back(m[t].intensity);
    }
    // A step's label is the decision on the reading after the window, not on
    // its last one: that next situation's actions are part of what made it
    // nearer the goal (its cluster holds them), and the last one's labels
    // resolved the ambiguity less often (common/learn/README.md).
    e.action = same ? m[at].action : m[at + len].action;
    e.set = same ? "path" : "path_step";
    set.examples.push_back(std::move(e));
  }
  if (p.mirror) st.mirrored = AppendMirrors(set);
  if (out) *out = std::move(g);
  if (stats) *stats = st;
  return set;
}

std::string ClusterGraph::Json() const {
  std::string s = "{\n \"situation_length\": " + std::to_string(situation_length) + ",\n \"goals\": [";
  for (size_t i = 0; i < goals.size(); ++i) s += (i ? ", " : "") + std::to_string(goals[i]);
  s += "],\n \"nodes\": [\n";
  char buf[256];
  for (size_t c = 0; c < nodes.size(); ++c) {
    const GraphNode& n = nodes[c];
    std::snprintf(buf, sizeof buf,
                  "  {\"id\": %zu, \"left\": %.6g, \"right\": %.6g, \"intensity\": %.6g, \"action\": %d, "
                  "\"members\": %zu, \"straight_only\": %s, \"on_path\": %s, \"goal\": %s, \"to_goal\": %s}%s\n",
                  c, n.left, n.right, n.intensity, n.action, n.members, n.straight_only ? "true" : "false", n.on_path ? "true" : "false",
                  n.goal ? "true" : "false",
                  c < to_goal.size() && to_goal[c] != kNoPath ? std::to_string(to_goal[c]).c_str() : "null",
                  c + 1 < nodes.size() ? "," : "");
    s += buf;
  }
  s += " ],\n \"edges\": [\n";
  bool first = true;
  for (size_t a = 0; a < adjacency.size(); ++a)
    for (size_t b = 0; b < adjacency[a].size(); ++b)
      if (adjacency[a][b] > 0) {
        std::snprintf(buf, sizeof buf, "%s  {\"from\": %zu, \"to\": %zu, \"count\": %d}", first ? "" : ",\n", a, b,
                      adjacency[a][b]);
        s += buf;
        first = false;
      }
  s += "\n ]\n}\n";
  return s;
}

}  // namespace shoal::learn
