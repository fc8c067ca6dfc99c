#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "common/base/atomic_file.h"
#include "common/control/explorers.h"
#include "common/control/network_controller.h"
#include "common/evaluate/evaluate.h"
#include "common/evaluate/explore.h"
#include "common/evaluate/teach.h"
#include "common/learn/cluster_graph.h"
#include "common/learn/learn.h"
#include "common/learn/onboard.h"
#include "common/learn/principle_parts.h"
#include "common/learn/qlearning.h"
#include "common/learn/reactive.h"
#include "common/learn/registry.h"
#include "common/learn/sensor_prediction.h"

namespace shoal::learn {
namespace {

memory::SensorActionPair Pair(double l, double r, int8_t a, uint64_t t) {
  return {.left = l, .intensity = 0.5 * (l + r), .right = r, .action = a, .tick = t, .time = 0.02 * static_cast<double>(t)};
}

// Principle parts for memories of a few dozen hand-made pairs: runs of
// `min_run`, a trend from one pair to the next, two readings a window, every
// position of a run, no mirrors.
PrincipleParams HandMadeParts(int min_run) {
  PrincipleParams p;
  p.history = 2;
  p.min_run = min_run;
  p.trend_window = 1;
  p.mirror = false;
  p.stride = 1;
  return p;
}

// Table 5.5 of the dissertation: energy at T+1 against T labels each row; row 1 is
// the dissertation's example of a misleading negative (straight was right there).
TEST(Reactive, LabelsTable5_5AsTheDissertationDoes) {
  const std::vector<memory::SensorActionPair> m = {Pair(10, 0, -1, 0), Pair(5, 6, 0, 1), Pair(5, 5, 0, 2),
                                                   Pair(7, 7, 0, 3)};
  ReactiveParams p;
  p.threshold = 0.05;
  p.step = 1;
  p.mirror = false;
  ReactiveStats st;
  const TrainingSet s = ReactiveSet(m, p, &st);
  ASSERT_EQ(s.examples.size(), 3u);
  EXPECT_FALSE(s.examples[0].negative);  // 10 -> 11
  EXPECT_EQ(s.examples[0].action, -1);
  EXPECT_TRUE(s.examples[1].negative);   // 11 -> 10: the misleading one
  EXPECT_EQ(s.examples[1].action, 0);
  EXPECT_FALSE(s.examples[2].negative);  // 10 -> 14
  EXPECT_EQ(st.positive, 2u);
  EXPECT_EQ(st.negative, 1u);
  p.positives_only = true;
  EXPECT_EQ(ReactiveSet(m, p).examples.size(), 2u);
  p.mirror = true;
  const TrainingSet mirrored = ReactiveSet(m, p);
  ASSERT_EQ(mirrored.examples.size(), 4u);
  EXPECT_EQ(mirrored.examples[2].action, 1);  // the left turn, mirrored, is a right turn
  EXPECT_EQ(mirrored.examples[2].window, (std::vector<double>{0, 10}));
}

TEST(Reactive, BadParametersAndShortMemoriesAreRefused) {
  const std::vector<memory::SensorActionPair> m = {Pair(1, 1, 0, 0), Pair(1, 1, 0, 1)};
  ReactiveParams p;
  p.threshold = 1.5;
  EXPECT_THROW(ReactiveSet(m, p), std::invalid_argument);
  p.threshold = 0.2;
  p.step = 5;
  EXPECT_THROW(ReactiveSet(m, p), std::invalid_argument);  // 2 pairs, step 5
}

// Table 5.10: a dropping straight run followed at once by a rising left run
// is trained as left — the action that made the intensity rise again.
TEST(PrincipleParts, ADroppingRunBorrowsTheNextRisingRunsAction) {
  const double intensity[] = {6, 5, 4, 3, 2, 1, 2, 3, 4, 5, 6};
  std::vector<memory::SensorActionPair> m;
  for (int t = 0; t < 11; ++t) m.push_back(Pair(intensity[t], intensity[t], static_cast<int8_t>(t < 6 ? 0 : -1), static_cast<uint64_t>(t)));
  PrincipleParams p = HandMadeParts(5);  // the table is shorter than the dissertation's 16-pair runs
  p.dropping_any_action = false;         // the dissertation's one-action runs, adjacent runs only
  p.borrow_gap = 2;
  std::vector<PartRun> runs;
  PrincipleStats st;
  const TrainingSet s = PrincipleSet(m, p, &runs, &st);
  ASSERT_GE(runs.size(), 2u);
  EXPECT_EQ(runs.front().part, Part::kDropping);
  EXPECT_EQ(runs.front().action, 0);
  EXPECT_EQ(runs.front().trained_as, -1);
  EXPECT_TRUE(runs.front().used);
  EXPECT_EQ(runs.back().part, Part::kRising);
  EXPECT_EQ(st.dropping_borrowed, 1u);
  for (const auto& e : s.examples) EXPECT_EQ(e.action, -1);  // every example teaches left
  EXPECT_EQ(s.examples.front().set, "DC_straight->left");
  EXPECT_EQ(s.examples.front().window.size(), 6u);  // 2 readings of L, R, I
}

// At 6 % ear noise, I's trend flips from pair to pair, so no 16-pair run
// keeps one trend and the memory teaches nothing; smoothed over a stretch
// chosen from the memory's own noise, its long rise and fall come back.
TEST(PrincipleParts, ASmoothedTrendSurvivesEarNoiseWhereTheRawOneDoesNot) {
  Rng rng(7);
  std::vector<memory::SensorActionPair> m;
  for (int t = 0; t < 600; ++t) {
    const double level = t < 300 ? 1 + 0.004 * t : 2.2 - 0.004 * (t - 300);  // up 0.4 % a pair, then down
    const double l = level * (1 + 0.06 * rng.Normal()), r = level * (1 + 0.06 * rng.Normal());
    m.push_back(Pair(l, r, static_cast<int8_t>(t < 300 ? 0 : 1), static_cast<uint64_t>(t)));
    m.back().intensity = 0.5 * (l + r);
  }
  const double noise = NoiseLevel(m);
  EXPECT_NEAR(noise, 0.06 / std::sqrt(2.0), 0.01);  // I is the mean of two ears
  PrincipleParams raw;
  raw.mirror = false;
  PrincipleStats st;
  EXPECT_TRUE(PrincipleSet(m, raw, nullptr, &st).examples.empty());
  EXPECT_EQ(st.runs[0] + st.runs[1] + st.runs[2], 0u);
  PrincipleParams smooth = raw;
  smooth.noise_z = 3;
  // The least k for which 3 s.d.s of the difference of two means 5 pairs
  // apart (sharing all but 5 pairs each) fit in the 1 % band.
  const int k = Smoothing(noise, smooth);
  auto sd = [&](int h) { return std::sqrt(2.0 * 5) * noise / (2.0 * h + 1); };
  EXPECT_LE(3 * sd(k), smooth.stable_band);
  EXPECT_GT(3 * sd(k - 1), smooth.stable_band);
  EXPECT_EQ(Smoothing(noise, raw), 0);
  std::vector<PartRun> runs;
  const TrainingSet set = PrincipleSet(m, smooth, &runs, &st);
  EXPECT_GE(st.runs[0], 1u);  // the rise ...
  EXPECT_GE(st.runs[2], 1u);  // ... and the fall
  EXPECT_FALSE(set.examples.empty());
  size_t rising = 0;
  for (const auto& run : runs)
    if (run.part == Part::kRising) rising += run.end - run.begin;
  EXPECT_GT(rising, 100u);  // a good part of the 300 rising pairs
  smooth.noise_z = -1;
  EXPECT_THROW(PrincipleSet(m, smooth), std::invalid_argument);
}

// The explorer hunts between a fall and the turn that ends it: the dropping
// run borrows across that search when it is at most borrow_gap pairs, and
// never across a run of its own.
TEST(PrincipleParts, ADroppingRunBorrowsAcrossAShortSearchOnly) {
  std::vector<memory::SensorActionPair> m;
  uint64_t t = 0;
  for (int i = 0; i < 20; ++i, ++t) m.push_back(Pair(60.0 - i, 60.0 - i, 0, t));                         // straight, falling
  for (int i = 0; i < 10; ++i, ++t) m.push_back(Pair(40.0, 40.0, static_cast<int8_t>(i % 2 ? 1 : -1), t));  // the search
  for (int i = 0; i < 20; ++i, ++t) m.push_back(Pair(40.0 + i, 40.0 + i, -1, t));                       // left, rising
  PrincipleParams p = HandMadeParts(8);
  std::vector<PartRun> runs;
  PrincipleStats st;
  PrincipleSet(m, p, &runs, &st);  // the default gap, 16
  ASSERT_EQ(runs.front().part, Part::kDropping);
  EXPECT_EQ(st.dropping_borrowed, 1u);
  EXPECT_EQ(runs.front().trained_as, -1);
  p.borrow_gap = 2;
  PrincipleSet(m, p, &runs, &st);
  EXPECT_EQ(st.dropping_borrowed, 0u);
  // A stable run of its own between the fall and the rise: no borrowing, whatever the gap.
  for (int i = 20; i < 30; ++i) m[static_cast<size_t>(i)].action = 1;
  p.borrow_gap = 64;
  PrincipleSet(m, p, &runs, &st);
  EXPECT_EQ(st.dropping_borrowed, 0u);
}

// An explorer that tries a new action whenever things get worse leaves a fall
// of mixed actions: the dissertation's segmentation calls it fluctuating; cut by the
// trend alone it is one dropping run, taught the action that ended it.
TEST(PrincipleParts, AFallOfMixedActionsBorrowsOnlyWhenCutByTheTrendAlone) {
  std::vector<memory::SensorActionPair> m;
  for (int t = 0; t < 20; ++t) m.push_back(Pair(40.0 - t, 40.0 - t, static_cast<int8_t>(t % 3 - 1), static_cast<uint64_t>(t)));
  for (int t = 20; t < 40; ++t) m.push_back(Pair(t, t, -1, static_cast<uint64_t>(t)));
  PrincipleParams p = HandMadeParts(8);
  p.dropping_any_action = false;
  PrincipleStats st;
  EXPECT_EQ(PrincipleSet(m, p, nullptr, &st).examples.size(), 20u);  // the rising run alone
  EXPECT_EQ(st.dropping_borrowed, 0u);
  p.dropping_any_action = true;
  std::vector<PartRun> runs;
  const TrainingSet s = PrincipleSet(m, p, &runs, &st);
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].part, Part::kDropping);
  EXPECT_EQ(runs[0].trained_as, -1);
  EXPECT_EQ(st.dropping_borrowed, 1u);
  EXPECT_EQ(s.examples.size(), 19u + 20u);
  EXPECT_EQ(s.examples.front().set, "DC_any->left");
  for (const auto& e : s.examples) EXPECT_EQ(e.action, -1);
}

TEST(PrincipleParts, ADroppingRunWithNoRisingRunAfterItIsUnused) {
  std::vector<memory::SensorActionPair> m;
  for (int t = 0; t < 40; ++t) m.push_back(Pair(40.0 - t, 40.0 - t, 0, static_cast<uint64_t>(t)));
  PrincipleParams p;
  p.mirror = false;
  PrincipleStats st;
  const TrainingSet s = PrincipleSet(m, p, nullptr, &st);
  EXPECT_TRUE(s.examples.empty());
  EXPECT_EQ(st.dropping_unused, 1u);
  p.history = 0;
  EXPECT_THROW(PrincipleSet(m, p), std::invalid_argument);
}

TEST(Grow, LearnsASeparableSetAndScoresPerClass) {
  TrainingSet s;
  for (int i = 0; i < 60; ++i) {
    const double d = 0.3 + 0.01 * i;
    s.examples.push_back({{1.0, 1.0 - d}, -1, false, "positive", false});  // louder left: left
    s.examples.push_back({{1.0 - d, 1.0}, 1, false, "positive", false});
    s.examples.push_back({{1.0, 1.0}, 0, false, "positive", false});
  }
  GrowParams p;
  p.ga.generations = 150;
  p.ga.seed = 3;
  ThreadPool pool(2);
  const GrowResult r = GrowNetwork(s, p, pool);
  EXPECT_GT(r.score, 0.95);
  for (double v : r.per_action) EXPECT_GT(v, 0.9);
  EXPECT_EQ(r.network.shape().output_kind, nn::OutputKind::kWinnerTakeAll);
  EXPECT_EQ(r.network.shape().input_transform, nn::InputTransform::kRelative);
  // The same seed on one thread gives the same network.
  ThreadPool one(1);
  EXPECT_EQ(GrowNetwork(s, p, one).network.weights(), r.network.weights());
  // The GA scores the whole set at once (DecideMany); one Decide per example
  // must give exactly the same per-class result.
  std::array<double, 3> right{}, count{};
  for (const auto& e : s.examples) {
    std::vector<double> x(e.window.size());
    nn::TransformWindow(r.network.shape().input_transform, 2, e.window, x);
    count[static_cast<size_t>(e.action + 1)] += 1;
    right[static_cast<size_t>(e.action + 1)] += r.network.Decide(x) - 1 == e.action;
  }
  for (size_t a = 0; a < 3; ++a) EXPECT_EQ(r.per_action[a], right[a] / count[a]) << "class " << a;
  EXPECT_EQ(r.score, (right[0] / count[0] + right[1] / count[1] + right[2] / count[2]) / 3);
  EXPECT_THROW(GrowNetwork(TrainingSet{}, p, pool), std::invalid_argument);
}

// The worst class weighted: the score is (1 - b) x the per-class mean + b x
// the worst class. Restarts keep the best of their runs, the first run being
// the one a single run grows.
TEST(Grow, ClassBalanceWeighsTheWorstClassAndRestartsKeepTheBestRun) {
  TrainingSet s;
  for (int i = 0; i < 40; ++i) {
    const double d = 0.02 + 0.005 * i;  // hard to tell from straight: the classes come out uneven
    s.examples.push_back({{1.0, 1.0 - d}, -1, false, "positive", false});
    s.examples.push_back({{1.0 - d, 1.0}, 1, false, "positive", false});
    s.examples.push_back({{1.0, 1.0 - d / 3}, 0, false, "positive", false});
  }
  GrowParams p;
  p.ga.generations = 20;
  p.ga.population = 12;
  p.ga.seed = 4;
  ThreadPool pool(1);
  GrowParams balanced = p;
  balanced.class_balance = 0.5;
  const GrowResult r = GrowNetwork(s, balanced, pool);
  double mean = 0, worst = 1;
  for (double v : r.per_action) mean += v / 3, worst = std::min(worst, v);
  ASSERT_LT(worst, mean - 0.01);  // uneven classes, or the check below could not tell
  EXPECT_NEAR(r.score, 0.5 * mean + 0.5 * worst, 1e-12);
  // Three restarts are the runs of seed 4 and two derived from it, the best
  // score kept; in this fixture a later run beats the first.
  GrowParams thrice = p;
  thrice.restarts = 3;
  std::vector<GrowResult> runs;
  for (int r = 0; r < 3; ++r) {
    GrowParams one = p;
    if (r > 0) one.ga.seed = Rng::Derive(p.ga.seed, 0x72657374ULL, static_cast<uint64_t>(r)).NextU64();
    runs.push_back(GrowNetwork(s, one, pool));
  }
  const auto best = std::max_element(runs.begin(), runs.end(),
                                     [](const GrowResult& x, const GrowResult& y) { return x.score < y.score; });
  ASSERT_GT(best->score, runs[0].score);
  const GrowResult b = GrowNetwork(s, thrice, pool);
  EXPECT_EQ(b.score, best->score);
  EXPECT_EQ(b.network.weights(), best->network.weights());
  thrice.restarts = 0;
  EXPECT_THROW(GrowNetwork(s, thrice, pool), std::invalid_argument);
  balanced.class_balance = 1.5;
  EXPECT_THROW(GrowNetwork(s, balanced, pool), std::invalid_argument);
}

TEST(Grow, WarnsWhenTheMemoryLacksAClass) {
  TrainingSet s;
  s.examples.push_back({{1.0, 0.5}, -1, false, "positive", false});
  s.examples.push_back({{1.0, 1.0}, 0, false, "positive", false});
  const auto w = Completeness(s, /*mirrored=*/false, {});
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("no usable right turns"), std::string::npos);
  EXPECT_NE(w[0].find("enable mirroring or explore longer"), std::string::npos);
}

// A learner's set may hold an action the memory never took (sensor
// prediction predicts every action's outcome): the memory is asked too.
TEST(Grow, WarnsWhenTheMemoryNeverTookATurn) {
  TrainingSet s;
  for (int a = -1; a <= 1; ++a) s.examples.push_back({{1.0, 1.0}, static_cast<int8_t>(a), false, "codebook", false});
  std::vector<memory::SensorActionPair> m;
  for (int t = 0; t < 10; ++t) m.push_back(Pair(1, 1, static_cast<int8_t>(t % 2 == 0 ? 0 : -1), static_cast<uint64_t>(t)));
  auto w = Completeness(s, /*mirrored=*/false, m);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0], "memory has no right turns: enable mirroring or explore longer");
  EXPECT_TRUE(Completeness(s, /*mirrored=*/true, m).empty());  // its mirrored left turns stand in
  for (auto& q : m) q.action = 0;
  w = Completeness(s, /*mirrored=*/true, m);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("no turns at all"), std::string::npos);
  m.back().action = 1;
  m.front().action = -1;
  EXPECT_TRUE(Completeness(s, /*mirrored=*/false, m).empty());
  for (auto& q : m) q.action = q.tick % 2 == 0 ? int8_t{-1} : int8_t{1};
  w = Completeness(s, /*mirrored=*/true, m);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0], "memory has no straight runs: explore longer (the network will not learn to go straight)");
  // No right turns taken and no usable left ones: mirroring has nothing to mirror.
  for (auto& q : m) q.action = q.tick % 2 == 0 ? int8_t{-1} : int8_t{0};
  s.examples = {s.examples[1]};  // the straight example only
  w = Completeness(s, /*mirrored=*/false, m);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_EQ(w[0], "memory has no usable left turns for this learner: explore longer (the network will not learn to go left)");
  EXPECT_EQ(w[1], "memory has no right turns: explore longer (the network will not learn to go right)");
}

// Table 6.5 and Floyd's algorithm of §6.3.2: the compressed memory
// {0,1,2,4,3,0,1,4,3,0} gives this adjacency, these shortest path lengths
// (no edge = unreachable, as the dissertation's initialisation must be read) and
// these routes to cluster 0.
TEST(ClusterGraph, Table6_5AdjacencyFloydAndPathsToTheGoal) {
  const std::vector<int> idx = {0, 1, 2, 4, 3, 0, 1, 4, 3, 0};
  const auto adj = Adjacency(idx, 5);
  const std::vector<std::vector<int>> want_adj = {
      {0, 2, 0, 0, 0}, {0, 0, 1, 0, 1}, {0, 0, 0, 0, 1}, {2, 0, 0, 0, 0}, {0, 0, 0, 2, 0}};
  EXPECT_EQ(adj, want_adj);  // counts; the dissertation's 0/1 table is adj > 0
  const ShortestPaths sp = FloydWarshall(adj);
  const std::vector<std::vector<int>> want_len = {
      {0, 1, 2, 3, 2}, {3, 0, 1, 2, 1}, {3, 4, 0, 2, 1}, {1, 2, 3, 0, 3}, {2, 3, 4, 1, 0}};
  EXPECT_EQ(sp.length, want_len);
  EXPECT_EQ(sp.Path(0, 0), (std::vector<int>{0}));
  EXPECT_EQ(sp.Path(1, 0), (std::vector<int>{1, 4, 3, 0}));
  EXPECT_EQ(sp.Path(2, 0), (std::vector<int>{2, 4, 3, 0}));
  EXPECT_EQ(sp.Path(3, 0), (std::vector<int>{3, 0}));
  EXPECT_EQ(sp.Path(4, 0), (std::vector<int>{4, 3, 0}));
  const ShortestPaths cut = FloydWarshall({{0, 1}, {0, 0}});
  EXPECT_EQ(cut.length[1][0], kNoPath);
  EXPECT_TRUE(cut.Path(1, 0).empty());
}

// A hand-made walk of 2-pair situations: X and Q quiet with mixed actions,
// T turning left with the left ear louder, G the goal, W louder than the goal
// with mixed actions (so on no path: paths start from quieter situations),
// Z quiet and straight. X is left once for Q (one step nearer G) and once for
// Z (no nearer): only the first is a path step; a reading lost between the
// second Q and T breaks that step. Windows on the situations' grid.
TEST(ClusterGraph, MixedWindowsJoinOnlyWhenTheMemoryLeftThemAlongAShortestPath) {
  using S = std::array<memory::SensorActionPair, 2>;
  auto sit = [](double l1, double r1, int a1, double l2, double r2, int a2) {
    return S{Pair(l1, r1, static_cast<int8_t>(a1), 0), Pair(l2, r2, static_cast<int8_t>(a2), 0)};
  };
  const S x = sit(0.2, 0.2, 0, 0.2, 0.2, +1), q = sit(0.2, 0.2, -1, 0.2, 0.2, +1), t = sit(0.5, 0.3, -1, 0.6, 0.4, -1),
          goal = sit(1, 1, 0, 1, 1, 0), w = sit(1.5, 1.5, -1, 1.5, 1.5, +1), z = sit(0.1, 0.1, 0, 0.1, 0.1, 0);
  std::vector<memory::SensorActionPair> m;
  uint64_t tick = 0;
  for (const S* s : {&x, &q, &t, &goal, &w, &goal, &x, &z, &q, &t, &q, &t, &goal, &goal}) {
    if (s == &t && m.size() == 18) ++tick;  // the reading lost before the second-last T
    for (auto pair : *s) {
      pair.tick = tick++;
      m.push_back(pair);
    }
  }
  ClusterGraphParams p;
  p.situation_length = 2;
  p.stride = 2;
  p.goal_intensity = 1.0;
  p.mirror = false;
  ClusterGraph g;
  ClusterGraphStats st;
  const TrainingSet with = ClusterGraphSet(m, p, &g, &st);
  ASSERT_EQ(g.nodes.size(), 6u);  // X, Q, T, G, W, Z in order of appearance
  EXPECT_EQ(g.goals, std::vector<int>{3});
  EXPECT_FALSE(g.nodes[4].on_path);    // W: louder than the goal
  EXPECT_EQ(g.paths.length[0][3], 3);  // X -> Q -> T -> G
  EXPECT_EQ(g.paths.length[5][3], 3);  // Z -> Q -> T -> G: leaving X for Z is no nearer
  EXPECT_EQ(st.windows, 14u);
  EXPECT_EQ(st.path_steps, 3u);            // X -> Q, Q -> T, Q -> T (the first and last Q)
  EXPECT_EQ(st.windows_mixed_action, 2u);  // X -> Z, and Q -> T across the lost reading
  EXPECT_EQ(st.windows_off_path, 1u);      // W
  std::vector<std::pair<std::string, int>> got;
  for (const auto& e : with.examples) got.emplace_back(e.set, e.action);
  // A step's label is the first action of the situation it stepped to (left
  // each time); each window of one action keeps its own.
  const std::vector<std::pair<std::string, int>> want = {
      {"path_step", -1}, {"path_step", -1}, {"path", -1}, {"path", 0}, {"path", 0}, {"path", 0},
      {"path", -1},      {"path_step", -1}, {"path", -1}, {"path", 0}, {"path", 0}};
  EXPECT_EQ(got, want);
  EXPECT_EQ(with.examples[0].window, (std::vector<double>{0.2, 0.2, 0.2, 0.2, 0.2, 0.2}));
  // Mirrored, every example comes back with the ears swapped and the action turned.
  p.mirror = true;
  const TrainingSet mirrored = ClusterGraphSet(m, p);
  ASSERT_EQ(mirrored.examples.size(), 2 * want.size());
  for (size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(mirrored.examples[want.size() + i].set, want[i].first);
    EXPECT_EQ(mirrored.examples[want.size() + i].action, -want[i].second);
  }
  p.mirror = false;
  // Every position: one window per pair that starts a whole situation.
  p.stride = 1;
  ClusterGraphSet(m, p, nullptr, &st);
  EXPECT_EQ(st.windows, m.size() - 1);
  p.stride = 2;
  // The dissertation's rule: windows of one action only.
  p.path_steps = false;
  const TrainingSet one_action = ClusterGraphSet(m, p, nullptr, &st);
  EXPECT_EQ(one_action.examples.size(), 8u);
  EXPECT_EQ(st.path_steps, 0u);
  for (const auto& e : one_action.examples) EXPECT_EQ(e.set, "path");
  p.stride = 0;
  EXPECT_THROW(ClusterGraphSet(m, p), std::invalid_argument);
}

// The breadth-first search that replaces Floyd-Warshall on large graphs: the
// same distances to the goal on Table 6.5 and on random sparse graphs, and
// every path it picks is made of edges and as short as that distance.
TEST(ClusterGraph, BreadthFirstToGoalGivesFloydsDistancesAndShortestPaths) {
  const auto table = Adjacency(std::vector<int>{0, 1, 2, 4, 3, 0, 1, 4, 3, 0}, 5);
  const PathsToGoal t = BreadthFirstToGoal(table, 0);
  EXPECT_EQ(t.length, (std::vector<int>{0, 3, 3, 1, 2}));
  EXPECT_EQ(t.Path(1), (std::vector<int>{1, 4, 3, 0}));
  EXPECT_EQ(t.Path(0), std::vector<int>{0});
  Rng rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 40 + static_cast<int>(rng.UniformInt(40));
    std::vector<int> walk;
    for (int k = 0; k < 3 * n; ++k) walk.push_back(static_cast<int>(rng.UniformInt(static_cast<uint32_t>(n))));
    const auto adj = Adjacency(walk, n);
    const int goal = static_cast<int>(rng.UniformInt(static_cast<uint32_t>(n)));
    const ShortestPaths floyd = FloydWarshall(adj);
    const PathsToGoal bfs = BreadthFirstToGoal(adj, goal);
    for (int c = 0; c < n; ++c) {
      ASSERT_EQ(bfs.length[static_cast<size_t>(c)], floyd.length[static_cast<size_t>(c)][static_cast<size_t>(goal)]);
      const std::vector<int> path = bfs.Path(c);
      if (bfs.length[static_cast<size_t>(c)] == kNoPath) {
        EXPECT_TRUE(path.empty());
        continue;
      }
      ASSERT_EQ(path.size(), static_cast<size_t>(bfs.length[static_cast<size_t>(c)]) + 1);
      for (size_t k = 1; k < path.size(); ++k)
        EXPECT_GT(adj[static_cast<size_t>(path[k - 1])][static_cast<size_t>(path[k])], 0);
      EXPECT_EQ(path.back(), goal);
    }
  }
}

// Above floyd_max_clusters the learner takes the breadth-first paths: on a
// memory whose shortest paths are unique the training set is the same.
TEST(ClusterGraph, TheBreadthFirstSwitchKeepsTheTrainingSetWhenPathsAreUnique) {
  std::vector<memory::SensorActionPair> m;
  const double levels[] = {0.2, 0.3, 0.45, 0.6, 0.8, 1.0, 1.0, 1.0};
  for (int lap = 0; lap < 3; ++lap)
    for (double v : levels)
      for (int k = 0; k < 2; ++k) {
        auto pair = Pair(v, v * (v < 1 ? 0.7 : 1.0), static_cast<int8_t>(v < 1 ? -1 : 0), m.size());
        m.push_back(pair);
      }
  ClusterGraphParams p;
  p.situation_length = 2;
  p.stride = 1;
  p.goal_intensity = 1.0;
  ClusterGraph floyd, bfs;
  const TrainingSet a = ClusterGraphSet(m, p, &floyd);
  p.floyd_max_clusters = 0;
  const TrainingSet b = ClusterGraphSet(m, p, &bfs);
  EXPECT_FALSE(floyd.paths.length.empty());
  EXPECT_TRUE(bfs.paths.length.empty());
  EXPECT_EQ(floyd.to_goal, bfs.to_goal);
  ASSERT_EQ(a.examples.size(), b.examples.size());
  ASSERT_FALSE(a.examples.empty());
  for (size_t i = 0; i < a.examples.size(); ++i) {
    EXPECT_EQ(a.examples[i].window, b.examples[i].window);
    EXPECT_EQ(a.examples[i].action, b.examples[i].action);
  }
  for (size_t c = 0; c < floyd.nodes.size(); ++c) EXPECT_EQ(floyd.nodes[c].on_path, bfs.nodes[c].on_path);
  p.floyd_max_clusters = -1;
  EXPECT_THROW(ClusterGraphSet(m, p), std::invalid_argument);
}

TEST(ClusterGraph, AGoalClusterThatDoesNotExistIsRefused) {
  std::vector<memory::SensorActionPair> m;
  for (int t = 0; t < 40; ++t) m.push_back(Pair(1.0 + 0.01 * t, 1.0 + 0.01 * t, 0, static_cast<uint64_t>(t)));
  ClusterGraphParams p;
  p.goal_cluster = 99;
  try {
    ClusterGraphSet(m, p);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("goal cluster 99 does not exist"), std::string::npos);
  }
  p.goal_cluster = -1;
  p.rbf_threshold = 0;
  EXPECT_THROW(ClusterGraphSet(m, p), std::invalid_argument);
  p.rbf_threshold = 0.9;
  ClusterGraph g;
  const TrainingSet s = ClusterGraphSet(m, p, &g);  // straight and balanced all along: the goal is found
  ASSERT_EQ(g.goals.size(), 1u);
  EXPECT_TRUE(g.nodes[static_cast<size_t>(g.goals[0])].goal);
  EXPECT_FALSE(s.examples.empty());
}

// Figs 2.5-2.6: the six-state world (two rows of three, goal G upper right,
// reward 100 on entering it, discount 0.9). Deterministic moves and alpha = 1
// give the dissertation's Q values exactly.
TEST(QLearning, SixStateWorldReachesTheDissertationsValues) {
  enum { UL, UM, UR, LL, LM, LR };
  enum { kLeft, kRight, kUp, kDown };
  auto move = [](int s, int a) -> int {  // -1: no such move
    const int row = s / 3, col = s % 3;
    if (a == kLeft) return col > 0 ? s - 1 : -1;
    if (a == kRight) return col < 2 ? s + 1 : -1;
    if (a == kUp) return row == 1 ? s - 3 : -1;
    return row == 0 ? s + 3 : -1;
  };
  QTable q(6, 4);
  for (int sweep = 0; sweep < 20; ++sweep)
    for (int s = 0; s < 6; ++s) {
      if (s == UR) continue;  // absorbing: nothing is learned there
      for (int a = 0; a < 4; ++a) {
        const int next = move(s, a);
        if (next < 0) continue;
        q.Update(s, a, next == UR ? 100 : 0, next, 1.0, 0.9);
      }
    }
  EXPECT_DOUBLE_EQ(q.at(UM, kRight), 100);
  EXPECT_DOUBLE_EQ(q.at(UM, kDown), 81);
  EXPECT_DOUBLE_EQ(q.at(UM, kLeft), 81);
  EXPECT_DOUBLE_EQ(q.at(UL, kRight), 90);
  EXPECT_DOUBLE_EQ(q.at(UL, kDown), 72.9);  // the dissertation prints 72 (0.9^3 * 100 = 72.9)
  EXPECT_DOUBLE_EQ(q.at(LR, kUp), 100);
  EXPECT_DOUBLE_EQ(q.at(LR, kLeft), 81);
  EXPECT_DOUBLE_EQ(q.at(LM, kRight), 90);
  EXPECT_DOUBLE_EQ(q.at(LM, kUp), 90);
  EXPECT_DOUBLE_EQ(q.at(LM, kLeft), 72.9);
  EXPECT_DOUBLE_EQ(q.at(LL, kRight), 81);
  EXPECT_DOUBLE_EQ(q.at(LL, kUp), 81);
}

TEST(QLearning, OnlineLearningIsDeterministicAndItsTableRoundTrips) {
  QLearnParams p;
  p.seconds = 20;
  const QLearnResult a = QLearnOnline(p), b = QLearnOnline(p);
  EXPECT_EQ(a.steps, 1000u);
  EXPECT_DOUBLE_EQ(a.experience_seconds, 20.0);
  EXPECT_EQ(FormatQTable(a.table, p), FormatQTable(b.table, p));
  QLearnParams back;
  const QTable t = ParseQTable(FormatQTable(a.table, p), "q.txt", &back);
  EXPECT_EQ(FormatQTable(t, back), FormatQTable(a.table, p));
  EXPECT_THROW(ParseQTable("shoal-qtable 2\n", "q.txt", &back), std::runtime_error);
  EXPECT_THROW(ParseQTable(FormatQTable(a.table, p).substr(0, 120), "q.txt", &back), std::runtime_error);
  p.alpha = 0;
  EXPECT_THROW(QLearnOnline(p), std::invalid_argument);
}

TEST(QLearning, AQTableFileIsAControllerByName) {
  QLearnParams p;
  p.seconds = 5;
  const std::string path = ::testing::TempDir() + "/q_" + std::to_string(getpid()) + ".txt";
  WriteFileAtomic(path, FormatQTable(QLearnOnline(p).table, p));
  const control::ControllerSpec s = ParseController("qtable:" + path);
  EXPECT_EQ(s.kind, "qtable");
  ASSERT_TRUE(s.custom);
  EXPECT_NE(s.custom(control::BodyLimits::From(p.sim)), nullptr);
  EXPECT_EQ(ParseController("classic").kind, "classic");  // the rest is control's
  try {
    ParseController("qtable:" + path + ".missing");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path + ".missing"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

// Tables 6.1-6.3: the candle/hand memory (warmth, action), situations of 4
// pairs; asked what follows (5, right) (6, right) (7, right), the codebook
// answers 8, and symmetric questions get their answers too.
TEST(SensorPrediction, TheCodebookAnswersTheCandleAndHandQuestion) {
  const std::vector<std::pair<double, double>> memory = {
      {5, 0}, {5, 0}, {5, 0}, {5, 0}, {5, -1}, {4, -1}, {3, -1}, {2, -1}, {2, 1}, {3, 1},
      {4, 1}, {5, 1}, {5, 1}, {6, 1}, {7, 1}, {8, 1}, {8, 0}, {8, 0}, {8, 0}, {8, 0}};
  std::vector<std::vector<double>> situations;
  for (size_t at = 0; at + 4 <= memory.size(); ++at) {
    std::vector<double> v;
    for (size_t t = at; t < at + 4; ++t) v.insert(v.end(), {memory[t].first, memory[t].second});
    situations.push_back(v);
  }
  Rng rng(7);
  const Codebook c = Kohonen(situations, 16, 200, 0.5, 0, rng);
  ASSERT_EQ(c.size(), 16u);
  const std::vector<double> warming = {5, 1, 6, 1, 7, 1};
  EXPECT_NEAR(Predict(c, warming, 2)[0], 8, 0.5);
  const std::vector<double> cooling = {5, -1, 4, -1, 3, -1};
  EXPECT_NEAR(Predict(c, cooling, 2)[0], 2, 0.5);
  const std::vector<double> resting = {8, 0, 8, 0, 8, 0};
  EXPECT_NEAR(Predict(c, resting, 2)[0], 8, 0.5);
  const std::vector<double> too_long(8, 0);
  EXPECT_THROW(Predict(c, too_long, 2), std::invalid_argument);
}

// A source off to the left, the robot turning in place: turning toward it
// raises the intensity the memory predicts, away lowers it; the rewarded set
// says so, mirrored elements say the opposite for the opposite side, and
// bad parameters are refused.
TEST(SensorPrediction, RewardsFollowTheEnergyTheMemoryPredicts) {
  sim::SimParams sp;
  sp.collisions = false;
  evaluate::ExploreParams ep;
  ep.sim = sp;
  ep.seconds = 60;
  control::PurposefulRandomExplorer explorer({}, control::BodyLimits::From(sp), Rng(3));
  const auto memory = evaluate::Explore(ep, explorer).pairs;
  SensorPredictionParams p;
  SensorPredictionStats st;
  Codebook code;
  const TrainingSet set = SensorPredictionSet(memory, p, &st, &code);
  ASSERT_EQ(set.examples.size(), 256u);
  EXPECT_EQ(st.mirrored, 128u);
  EXPECT_EQ(code.size(), 256u);
  // Where one ear is clearly louder, turning toward it must win more often than turning away.
  int toward = 0, away = 0;
  for (const auto& e : set.examples) {
    ASSERT_TRUE(e.rewarded);
    const double l = e.window[0], r = e.window[1];
    if (std::abs(l - r) < 0.2) continue;
    const int toward_action = l > r ? -1 : 1;
    toward += e.action == toward_action;
    away += e.action == -toward_action;
  }
  EXPECT_GT(toward, away + away / 4) << toward << " toward, " << away << " away";
  // Element j and its mirror j + 128: rewards swapped left for right.
  for (size_t j = 0; j < 128; ++j) {
    EXPECT_DOUBLE_EQ(set.examples[j].window[0], set.examples[j + 128].window[1]);
    EXPECT_NEAR(set.examples[j].reward[1], set.examples[j + 128].reward[1], 1e-12);
  }
  p.codebook_size = 0;
  EXPECT_THROW(SensorPredictionSet(memory, p), std::invalid_argument);
  p.codebook_size = 128;
  EXPECT_THROW(SensorPredictionSet(std::span(memory).first(10), p), std::invalid_argument);
}

// §4.2.3: the teacher's samples are labelled by the sector the source is in;
// a source on the robot's left is louder in its left ear wherever it is, the
// front sector is balanced, and the set is the samples (plus mirrors).
TEST(Onboard, TheTeachersSamplesAreLabelledBySector) {
  evaluate::TeachParams tp;
  tp.positions = 30;
  tp.samples = 2;
  const evaluate::TeachResult r = evaluate::Teach(tp);
  ASSERT_EQ(r.pairs.size(), 180u);
  EXPECT_EQ(r.per_sector, (std::array<size_t, 3>{60, 60, 60}));
  for (const auto& q : r.pairs) {
    if (q.action == -1) {
      EXPECT_GT(q.left, q.right);
    } else if (q.action == 1) {
      EXPECT_GT(q.right, q.left);
    } else {
      EXPECT_LT(std::abs(q.left - q.right) / std::max(q.left, q.right), 0.5);
    }
  }
  OnboardStats st;
  const TrainingSet set = OnboardSet(r.pairs, {}, &st);
  EXPECT_EQ(set.examples.size(), 360u);
  EXPECT_EQ(st.mirrored, 180u);
  EXPECT_EQ(set.per_action(), (std::array<size_t, 3>{120, 120, 120}));
  EXPECT_THROW(OnboardSet({}, {}), std::invalid_argument);
  tp.front_deg = 95;
  EXPECT_THROW(evaluate::Teach(tp), std::invalid_argument);
}

// From 100 s of purposeful exploration to a follower that holds the two-lap
// course, without a single trial run of a candidate network.
TEST(EndToEnd, MemoryToFollowerCompletesTheTwoLapCourse) {
  sim::SimParams sp;
  sp.collisions = false;
  evaluate::ExploreParams ep;
  ep.sim = sp;
  control::PurposefulRandomExplorer explorer({}, control::BodyLimits::From(sp), Rng(1));
  const auto memory = evaluate::Explore(ep, explorer).pairs;
  ThreadPool pool(2);
  evaluate::TeachParams tp;
  tp.sim = sp;
  tp.sim.sensor_noise = 0.02;
  const auto samples = evaluate::Teach(tp).pairs;
  // Each memory learner as shoal learn and shoal study run it (its set, fitness and GA).
  for (int learner = 0; learner < 5; ++learner) {
    GrowParams gp;
    TrainingSet set;
    const std::string name = learner < 4 ? LearnerNames(LearnerInput::kMemory)[static_cast<size_t>(learner)] : "onboard-estimation";
    if (learner < 4) {
      gp = FindLearner(name).grow;
      set = BuildSet(FindLearner(name), {memory}, {}).set;
    } else {
      set = OnboardSet(samples, {});
    }
    const GrowResult r = GrowNetwork(set, gp, pool);
    auto net = std::make_shared<const nn::Network>(r.network);
    for (uint64_t seed = 1; seed <= 3; ++seed) {
      evaluate::EvaluationParams p;
      p.course.waypoints = {{0, 30}, {60, 30}, {60, 0}, {0, 0}};
      p.sim.sensor_noise = 0.02;
      p.seed = seed;
      control::NetworkController c(net, control::BodyLimits::From(p.sim));
      const auto e = evaluate::Evaluate(p, c);
      EXPECT_TRUE(e.completed) << name;
      EXPECT_EQ(e.lost_events, 0) << name;
      EXPECT_LT(e.mean_distance, 3.0) << name;
    }
  }
}

}  // namespace
}  // namespace shoal::learn
