#include "common/observer/graph_observer.h"

#include <gtest/gtest.h>

#include <string>

#include "common/evaluate/explore.h"

namespace shoal::observer {
namespace {

using memory::SensorActionPair;

// A graph of one-pair situations (L, R relative; I over a peak of 1; A), so
// that a reading is its own situation and every case can be written by hand.
learn::ClusterGraph HandGraph(const std::vector<std::vector<double>>& codes, const std::vector<int>& walk, int goal) {
  learn::ClusterGraph g;
  g.situation_length = 1;
  g.peak = 1;
  g.codebook = codes;
  g.nodes.resize(codes.size());
  g.indices = walk;
  for (int c : walk) g.lead_actions.push_back(static_cast<int8_t>(codes[static_cast<size_t>(c)][3]));
  g.goals = {goal};
  return g;
}

// c0 left louder turning left, c1 balanced and straight (the goal), c2 c0's mirror.
learn::ClusterGraph Triangle() {
  return HandGraph({{1, 0.5, 0.2, -1}, {1, 1, 0.5, 0}, {0.5, 1, 0.2, 1}}, {0, 1, 2, 1, 0, 1}, 1);
}

SensorActionPair Pair(const std::vector<double>& code, uint64_t tick) {
  SensorActionPair p;
  p.left = code[0];
  p.right = code[1];
  p.intensity = code[2];
  p.action = static_cast<int8_t>(code[3]);
  p.tick = tick;
  return p;
}

ObserverParams Plain() {
  ObserverParams p;
  p.mirror = p.interpolate = p.extrapolate = false;
  return p;
}

TEST(GraphObserverTest, PredictsWhatTheMemorySawAfterEachAction) {
  const GraphObserver o(Triangle(), Plain(), 0.02);
  EXPECT_EQ(o.nodes().size(), 3u);
  const auto from1_right = o.Predict(1, 1);
  ASSERT_EQ(from1_right.size(), 1u);
  EXPECT_EQ(from1_right[0].first, 2);
  EXPECT_DOUBLE_EQ(from1_right[0].second, 1.0);
  EXPECT_TRUE(o.Predict(1, 0).empty());  // the memory never went straight on from the goal
  EXPECT_EQ(o.nodes()[0].to_goal, 1);
  EXPECT_EQ(o.nodes()[1].to_goal, 0);
}

TEST(GraphObserverTest, SharesOfAPredictionFollowTheMemorysCounts) {
  // From c1 turning left the memory went to c0 twice and to c3 once.
  const auto g = HandGraph({{1, 0.5, 0.2, -1}, {1, 1, 0.5, 0}, {0.5, 1, 0.2, 1}, {1, 0.1, 0.05, -1}},
                           {1, 0, 1, 0, 1, 3, 0, 1}, 1);
  const GraphObserver o(g, Plain(), 0.02);
  auto p = o.Predict(1, -1);
  ASSERT_EQ(p.size(), 2u);
  std::sort(p.begin(), p.end());
  EXPECT_EQ(p[0].first, 0);
  EXPECT_NEAR(p[0].second, 2.0 / 3, 1e-12);
  EXPECT_EQ(p[1].first, 3);
  EXPECT_NEAR(p[1].second, 1.0 / 3, 1e-12);
}

TEST(GraphObserverTest, LocatesKnownSituationsAndCallsOthersUnknown) {
  GraphObserver o(Triangle(), Plain(), 0.02);
  const auto& a = o.Update(Pair({1, 0.52, 0.21, -1}, 0));
  EXPECT_TRUE(a.ready);
  EXPECT_EQ(a.cluster, 0);
  EXPECT_GT(a.confidence, 0.99);
  EXPECT_EQ(a.progress, 1);
  const auto& b = o.Update(Pair({0.1, 1, 2.0, -1}, 1));  // loud, right louder, turning left: never lived
  EXPECT_EQ(b.cluster, -1);
  EXPECT_EQ(b.progress, -1);
  EXPECT_TRUE(b.departed);
}

TEST(GraphObserverTest, TheSurpriseRateStaysLowOnTheRememberedWalkAndRisesOffIt) {
  ObserverParams p = Plain();
  p.surprise_s = 0.5;
  p.locate_similarity = p.predict_similarity = 0.8;
  GraphObserver o(Triangle(), p, 0.02);
  const std::vector<std::vector<double>> codes = {{1, 0.5, 0.2, -1}, {1, 1, 0.5, 0}, {0.5, 1, 0.2, 1}};
  const int walk[] = {0, 1, 2, 1};
  uint64_t t = 0;
  for (int lap = 0; lap < 100; ++lap)
    for (int c : walk) o.Update(Pair(codes[static_cast<size_t>(c)], t++));
  EXPECT_EQ(o.counts().departed, 0u);
  EXPECT_GT(o.counts().checked, 390u);
  EXPECT_EQ(o.last().surprise_rate, 0.0);
  EXPECT_FALSE(o.last().surprised);
  // The left ear at a third of its gain: c1 reads as a situation the memory never had.
  uint64_t crossed = 0;
  for (int lap = 0; lap < 100 && !crossed; ++lap)
    for (int c : walk) {
      auto code = codes[static_cast<size_t>(c)];
      code[0] /= 3;
      if (o.Update(Pair(code, t++)).surprised && !crossed) crossed = t;
    }
  ASSERT_GT(crossed, 0u);
  EXPECT_GT(o.counts().departed, 0u);
}

TEST(GraphObserverTest, AStuckRobotFollowsTheGraphsPathOutAndStopsWhenNearer) {
  ObserverParams p = Plain();
  p.stuck_s = 1.0;
  GraphObserver o(Triangle(), p, 0.02);
  // Sitting in c0, turning left (its greedy action) for ever, ever quieter:
  // the memory never went nearer the goal that way; it went straight into c1.
  auto fading = [](uint64_t t) {
    const double f = 1 - 0.002 * static_cast<double>(t);
    return std::vector<double>{f, 0.5 * f, 0.2 * f, -1};
  };
  uint64_t t = 0, stuck_at = 0;
  int8_t escape = 99;
  for (; t < 200 && !stuck_at; ++t) {
    const auto& s = o.Update(Pair(fading(t), t));
    if (s.stuck) stuck_at = t, escape = s.escape_action;
  }
  // stuck_s of ticks with nothing gained, and the level (smoothed over 1 s, so
  // it lags the readings) down 5 %.
  EXPECT_GE(stuck_at, 50u);
  EXPECT_LE(stuck_at, 80u);
  EXPECT_TRUE(o.last().escaping);
  EXPECT_EQ(escape, 0);
  // Taking the escape's action, the robot reaches the goal's situation: the escape ends, gained.
  const auto& s = o.Update(Pair({1, 1, 0.5, 0}, t));
  EXPECT_FALSE(s.escaping);
  EXPECT_EQ(s.progress, 0);
  EXPECT_EQ(o.counts().escapes_gained, 1u);
}

// The triangle and c3, left louder going straight, from which the memory
// went straight on to the goal and also turned left into c0.
learn::ClusterGraph WithStraight() {
  return HandGraph({{1, 0.5, 0.2, -1}, {1, 1, 0.5, 0}, {0.5, 1, 0.2, 1}, {1, 0.5, 0.2, 0}}, {0, 1, 2, 1, 3, 1, 3, 0, 1}, 1);
}

TEST(GraphObserverTest, NoEscapeWhileTheLevelHolds) {
  ObserverParams p = Plain();
  p.stuck_s = 1.0;
  {
    // c3 straight on, fading by less than level_gain, then at one level.
    GraphObserver o(WithStraight(), p, 0.02);
    for (uint64_t t = 0; t < 400; ++t) {
      const double f = 1 - 0.001 * static_cast<double>(std::min<uint64_t>(t, 30));
      o.Update(Pair({f, 0.5 * f, 0.2 * f, 0}, t));
    }
    EXPECT_EQ(o.counts().stuck, 0u);
  }
  {
    // c0 turning left for ever at one level: a robot keeping its place, not trapped.
    GraphObserver o(Triangle(), p, 0.02);
    for (uint64_t t = 0; t < 400; ++t) o.Update(Pair({1, 0.5, 0.2, -1}, t));
    EXPECT_EQ(o.counts().stuck, 0u);
  }
}

TEST(GraphObserverTest, DoingOneThingAllAlongWhileTheLevelFallsIsStuckEvenWhereItOnceGained) {
  // c3 going straight has led to the goal before; but straight for stuck_s,
  // ever quieter (a leader behind, not ahead), is a trap all the same, and
  // the escape takes another action than the one that failed.
  ObserverParams p = Plain();
  p.stuck_s = 1.0;
  GraphObserver o(WithStraight(), p, 0.02);
  uint64_t stuck_at = 0;
  int8_t escape = 99;
  for (uint64_t t = 0; t < 200 && !stuck_at; ++t) {
    const double f = 1 - 0.002 * static_cast<double>(t);
    const auto& s = o.Update(Pair({f, 0.5 * f, 0.2 * f, 0}, t));
    if (s.stuck) stuck_at = t, escape = s.escape_action;
  }
  EXPECT_GE(stuck_at, 50u);
  EXPECT_LE(stuck_at, 80u);
  EXPECT_EQ(escape, -1);  // into c0, one step from the goal as c3 is, by the other action the memory took
}

TEST(GraphObserverTest, MirrorsPostulateWhatTheMemoryNeverSawAndAMeetingDecides) {
  // c3 is a hard left the memory saw once; its mirror, a hard right, it never saw.
  const auto g = HandGraph({{1, 0.5, 0.2, -1}, {1, 1, 0.5, 0}, {0.5, 1, 0.2, 1}, {1, 0.1, 0.05, -1}},
                           {0, 1, 2, 1, 0, 1, 3, 0, 1}, 1);
  ObserverParams p = Plain();
  p.mirror = true;
  p.locate_similarity = 0.9;
  const std::vector<double> hard_right = {0.1, 1, 0.05, 1};
  {
    ObserverParams plain = Plain();
    plain.locate_similarity = 0.9;
    GraphObserver without(g, plain, 0.02);
    EXPECT_EQ(without.Locate(hard_right), -1);
  }
  GraphObserver o(g, p, 0.02);
  ASSERT_EQ(o.nodes().size(), 5u);  // c0 and c2 are each other's mirrors, c1 its own
  EXPECT_EQ(o.postulated(), 1u);
  const int m3 = 4;
  EXPECT_EQ(o.nodes()[m3].origin, Origin::kMirror);
  EXPECT_EQ(o.nodes()[m3].to_goal, 2);  // via c2, mirrored from c3 -> c0 -> c1
  bool postulated = false;
  EXPECT_EQ(o.Locate(hard_right, nullptr, &postulated), m3);
  EXPECT_TRUE(postulated);
  // Met, and what followed was what the mirror predicted (c2 after turning right): confirmed.
  GraphObserver confirm = o;
  EXPECT_TRUE(confirm.Update(Pair(hard_right, 0)).postulated);
  EXPECT_FALSE(confirm.Update(Pair({0.5, 1, 0.2, 1}, 1)).departed);
  EXPECT_EQ(confirm.nodes()[m3].kind, NodeKind::kConfirmed);
  EXPECT_EQ(confirm.counts().confirmed, 1u);
  // Met, and the world went elsewhere: discarded, never located again.
  GraphObserver discard = o;
  discard.Update(Pair(hard_right, 0));
  EXPECT_TRUE(discard.Update(Pair({1, 0.2, 0.9, 1}, 1)).departed);
  EXPECT_EQ(discard.nodes()[m3].kind, NodeKind::kDiscarded);
  EXPECT_EQ(discard.Locate(hard_right), -1);
}

TEST(GraphObserverTest, InterpolationsAndExtrapolationsArePostulatedOnlyWhereNothingIsNear) {
  // c0 -> c1 far apart; c1 a dead end the memory never left.
  const auto g = HandGraph({{1, 0.2, 0.1, 0}, {1, 1, 0.9, 0}}, {0, 1}, 1);
  ObserverParams p = Plain();
  p.interpolate = true;
  GraphObserver mid(g, p, 0.02);
  ASSERT_EQ(mid.nodes().size(), 3u);
  EXPECT_EQ(mid.nodes()[2].origin, Origin::kInterpolation);
  EXPECT_NEAR(mid.code(2)[1], 0.6, 1e-12);
  EXPECT_NEAR(mid.code(2)[2], 0.5, 1e-12);
  EXPECT_EQ(mid.nodes()[2].to_goal, 1);
  p.interpolate = false;
  p.extrapolate = true;
  GraphObserver on(g, p, 0.02);
  ASSERT_EQ(on.nodes().size(), 3u);
  EXPECT_EQ(on.nodes()[2].origin, Origin::kExtrapolation);
  EXPECT_NEAR(on.code(2)[2], 1.7, 1e-12);  // the intensity's trend, one step on
  EXPECT_EQ(on.nodes()[2].to_goal, -1);    // beyond the goal: no way back was ever seen
}

TEST(GraphObserverTest, BadGraphsAreRefusedWithWhatIsWrong) {
  learn::ClusterGraph empty;
  empty.situation_length = 1;
  try {
    GraphObserver o(empty, {}, 0.02);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("empty"), std::string::npos) << e.what();
  }
  // The goal, c1, is where the memory began and never came back to.
  try {
    GraphObserver o(HandGraph({{1, 0.5, 0.2, -1}, {1, 1, 0.5, 0}, {0.5, 1, 0.2, 1}}, {1, 0, 2}, 1), Plain(), 0.02);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("goal cluster 1 is unreachable"), std::string::npos) << e.what();
  }
  const auto memory = evaluate::PurposefulMemory(0.1);
  try {
    GraphObserver::FromMemory(memory, {}, {}, 0.02);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("needs at least two situations"), std::string::npos) << e.what();
  }
  ObserverParams bad;
  bad.surprise_threshold = 1.5;
  try {
    GraphObserver o(Triangle(), bad, 0.02);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("observer.surprise_threshold"), std::string::npos) << e.what();
  }
}

// Situations of 2 pairs: where the next pair would be located is where it is
// located once taken in, tick after tick of a real memory.
TEST(GraphObserverTest, LocateNextAgreesWithUpdateOverARealMemory) {
  const auto memory = evaluate::PurposefulMemory(60, 1);
  GraphObserver o = GraphObserver::FromMemory(memory, DefaultGraphParams(), {}, 0.02);
  ASSERT_EQ(o.situation_length(), 2);
  const auto other = evaluate::PurposefulMemory(20, 2);
  int located = 0;
  for (size_t i = 0; i < other.size(); ++i) {
    const int next = o.LocateNext(other[i]);
    const int now = o.Update(other[i]).cluster;
    ASSERT_EQ(next, i == 0 ? -1 : now) << i;
    located += now >= 0;
  }
  EXPECT_GT(located, 900);
}

// A real memory: the purposeful explorer's. Another run of the same explorer
// in the same world surprises the observer little; the same run heard through
// a fouled left ear surprises it much more.
TEST(GraphObserverTest, AFouledEarSurprisesAnObserverBuiltFromAHealthyMemory) {
  const auto memory = evaluate::PurposefulMemory(100, 1);
  const auto other = evaluate::PurposefulMemory(100, 2);
  const ObserverParams p;
  const GraphObserver built = GraphObserver::FromMemory(memory, DefaultGraphParams(), p, 0.02);
  auto replay = [&](double left_gain) {
    GraphObserver o = built;
    double sum = 0;
    for (auto q : other) {
      q.left *= left_gain;
      q.intensity = 0.5 * (q.left + q.right);
      sum += o.Update(q).surprise_rate;
    }
    return sum / static_cast<double>(other.size());
  };
  const double healthy = replay(1.0), fouled = replay(0.5);
  EXPECT_LT(healthy, p.surprise_threshold);
  EXPECT_GT(fouled, 4 * healthy);
  std::printf("mean surprise rate: healthy %.3f, left ear at 0.5 %.3f\n", healthy, fouled);
}

}  // namespace
}  // namespace shoal::observer
