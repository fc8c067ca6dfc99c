#include "common/train/sessions.h"

#include <gtest/gtest.h>

#include <limits>

namespace shoal::train {
namespace {

TEST(SessionsTest, ValidationKeepsTheLowestCostAndTheFirstOfATie) {
  EXPECT_EQ(ChooseByValidation({3.0, 1.5, 2.0}), 1);
  EXPECT_EQ(ChooseByValidation({1.0, 2.0, 1.0}), 0);
  EXPECT_THROW(ChooseByValidation({}), std::invalid_argument);
}

TEST(SessionsTest, FormationRanksLostLeadersThenTouchingSiblingsThenMarginThenContactsThenDistance) {
  const double inf = std::numeric_limits<double>::infinity();
  // Fewer lost leaders win over everything else.
  EXPECT_EQ(ChooseInFormation({{2, 5.0, 1.0}, {1, 0.1, 9.0}}, 0.25), 1);
  // Siblings that touch lose to siblings apart.
  EXPECT_EQ(ChooseInFormation({{0, 0.2, 1.0}, {0, 0.3, 2.0}}, 0.25), 1);
  // The wider margin wins ...
  EXPECT_EQ(ChooseInFormation({{0, 0.61, 1.0}, {0, 0.84, 2.0}}, 0.25), 1);
  // ... to a tenth of a metre: margins alike leave it to the mean distance.
  EXPECT_EQ(ChooseInFormation({{0, 0.81, 2.0}, {0, 0.84, 1.0}}, 0.25), 1);
  EXPECT_EQ(ChooseInFormation({{0, 0.84, 2.0}, {0, 0.81, 1.0}}, 0.25), 1);
  // No siblings (a line): the mean distance decides.
  EXPECT_EQ(ChooseInFormation({{0, inf, 1.4}, {0, inf, 1.2}}, 0.25), 1);
  // Fewer contacts after settling come before the distance; the margin before them.
  EXPECT_EQ(ChooseInFormation({{0, inf, 1.2, 3}, {0, inf, 1.4, 0}}, 0.25), 1);
  EXPECT_EQ(ChooseInFormation({{0, 0.61, 1.2, 0}, {0, 0.84, 1.4, 9}}, 0.25), 1);
}

TEST(SessionsTest, SessionsGrowWithConsecutiveSeedsAndAreDeterministicAtAnyThreadCount) {
  SessionsParams p;
  p.base.ga.population = 8;
  p.base.ga.generations = 3;
  p.base.task.tests = 1;
  p.sessions = 3;
  p.seed = 4;
  p.validation_tests = 4;
  ThreadPool one(1), two(2);
  std::vector<int> seen;
  const Sessions a = GrowSessions(p, one, [&](int s, const ga::GenerationStats&) { seen.push_back(s); });
  const Sessions b = GrowSessions(p, two);
  ASSERT_EQ(a.grown.size(), 3u);
  EXPECT_EQ(seen.front(), 0);
  EXPECT_EQ(seen.back(), 2);
  EXPECT_EQ(a.validation, b.validation);
  EXPECT_EQ(a.chosen, b.chosen);
  EXPECT_EQ(a.chosen, ChooseByValidation(a.validation));
  EXPECT_TRUE(a.best().best == b.best().best);
  EXPECT_EQ(a.chosen_seed(p), 4u + static_cast<uint64_t>(a.chosen));
  // Session 1 is the GA grown alone with seed 5.
  TrainParams t = p.base;
  t.ga.seed = 5;
  EXPECT_TRUE(GrowController(t, one).best == a.grown[1].best);
  const auto curve = MeanCurve(a.grown);
  ASSERT_EQ(curve.size(), 3u);
  EXPECT_EQ(curve[0].sessions, 3);
  EXPECT_DOUBLE_EQ(curve[0].best,
                   (a.grown[0].ga.history[0].best + a.grown[1].ga.history[0].best + a.grown[2].ga.history[0].best) / 3);
  p.sessions = 0;
  EXPECT_THROW(GrowSessions(p, one), std::invalid_argument);
}

}  // namespace
}  // namespace shoal::train
