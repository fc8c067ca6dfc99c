#include "common/study/study.h"

#include <gtest/gtest.h>

#include "common/base/stats.h"
#include "common/control/classic_logic.h"

namespace shoal::study {
namespace {

// A short course keeps each run to a fraction of a second.
StudySetup SmallSetup() {
  StudySetup s;
  s.eval.course.waypoints = {{0, 30}, {60, 30}, {60, 0}, {0, 0}};
  s.eval.sim.sensor_noise = 0.02;
  s.eval.seed = 5;
  return s;
}

MakeController Classic(const StudySetup& s, std::vector<uint64_t>* seen = nullptr) {
  return [&s, seen](uint64_t seed) {
    if (seen) seen->push_back(seed);
    return std::make_unique<control::ClassicLogicController>(s.settings.classic, s.body());
  };
}

TEST(StudyTest, EvaluateSeedsRunsConsecutiveSeedsAndSummarisesThem) {
  const StudySetup s = SmallSetup();
  std::vector<uint64_t> seen;
  const SeedRuns r = EvaluateSeeds(s.eval, 3, Classic(s, &seen), true);
  EXPECT_EQ(seen, (std::vector<uint64_t>{5, 6, 7}));
  ASSERT_EQ(r.runs.size(), 3u);
  EXPECT_FALSE(r.runs[0].time.empty());  // the first recorded
  EXPECT_TRUE(r.runs[1].time.empty());
  int completed = 0;
  std::vector<double> d;
  for (const auto& run : r.runs) completed += run.completed, d.push_back(run.mean_distance);
  EXPECT_EQ(r.completed, completed);
  EXPECT_EQ(r.mean_distance(), Median(d));
  EXPECT_TRUE(r.held_all());
  // The same seeds give the same numbers.
  EXPECT_EQ(EvaluateSeeds(s.eval, 3, Classic(s)).mean_distance(), r.mean_distance());
  EXPECT_THROW(EvaluateSeeds(s.eval, 0, Classic(s)), std::invalid_argument);
}

TEST(StudyTest, JudgePassesTheReferenceAndFailsAFollowerThatStandsStill) {
  const StudySetup s = SmallSetup();
  const Judged ref = Judge(s.eval, 2, Classic(s), {});
  EXPECT_TRUE(ref.ok);
  EXPECT_TRUE(Judge(s.eval, 2, Classic(s), {ref.mean_distance, ref.course_diff}).ok);
  // Held to a tenth of its own distance, the same follower fails.
  EXPECT_FALSE(Judge(s.eval, 2, Classic(s), {0.1 * ref.mean_distance, ref.course_diff}).ok);
}

TEST(StudyTest, TableRowsAreTheRegistrysLearnersBetweenTheBaselines) {
  const auto names = Table71Rows();
  ASSERT_EQ(names.size(), 2 + learn::Learners().size() - 1 + 1);  // ga-sim is the chapter-3 GA's row
  EXPECT_EQ(names.front(), "classic logic");
  EXPECT_EQ(names[2], "onboard-estimation");  // the registry's names, as --part ambiguity takes them
  EXPECT_EQ(names.back(), "q-learning");
}

TEST(StudyTest, Table71JudgesEachFollowerOnEveryEvaluationSeed) {
  const StudySetup s = SmallSetup();
  ThreadPool pool(2);
  TableParams p;
  p.table_seeds = 2;
  p.eval_seeds = 3;
  p.only = {"classic logic"};
  const auto rows = Table71(s, p, pool);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].learner, "classic logic");
  EXPECT_EQ(rows[0].followers, 2);
  EXPECT_EQ(rows[0].runs, 6);
  EXPECT_EQ(rows[0].mean_distance.size(), 6u);
  EXPECT_EQ(rows[0].runs_held, 6);
  EXPECT_EQ(rows[0].followers_holding, 2);
  p.only = {"no such row"};
  EXPECT_THROW(Table71(s, p, pool), std::invalid_argument);
  p.only = {};
  p.eval_seeds = 0;
  EXPECT_THROW(Table71(s, p, pool), std::invalid_argument);
}

TEST(StudyTest, PassedAtIsTheFirstPassingBudget) {
  EfficiencyRow row;
  EXPECT_FALSE(row.passed_at());
  row.curve = {{5, {}}, {10, {}}, {20, {}}};
  row.curve[1].judged.ok = row.curve[2].judged.ok = true;
  EXPECT_EQ(row.passed_at(), 1u);
}

TEST(StudyTest, AmbiguityStudyCountsEachMemoryOnceAndRefusesBadInput) {
  AmbiguityStudyInputs in;
  in.explore.seconds = 40;
  in.eval = SmallSetup().eval;
  ThreadPool pool(2);
  AmbiguityStudyParams p;
  p.first = p.last = 2;
  p.learners = {"reactive"};
  p.eval_seeds = 1;
  const auto rows = AmbiguityStudy(in, p, pool);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].memories, 1);
  EXPECT_TRUE(rows[0].failures.empty());
  EXPECT_LE(rows[0].fast_resolved, rows[0].fast_symmetric);
  EXPECT_LE(rows[0].fast_symmetric + rows[0].slow_symmetric, 2);
  EXPECT_EQ(rows[0].course_diff.size(), 1u);
  p.learners = {"onboard-estimation"};
  EXPECT_THROW(AmbiguityStudy(in, p, pool), std::invalid_argument);
  p.learners = {"reactive"};
  p.first = 3;
  EXPECT_THROW(AmbiguityStudy(in, p, pool), std::invalid_argument);
}

TEST(StudyTest, RobustnessJudgesEveryFollowerOnEveryCourseInEveryCondition) {
  const StudySetup s = SmallSetup();
  ThreadPool pool(2);
  RobustnessParams p;
  p.only = {"classic logic"};
  p.memories = 2;
  Condition deaf;  // a left ear that hears almost nothing: classic logic circles
  deaf.name = "left gain 0.05";
  deaf.left_gain = 0.05;
  p.conditions = {RobustnessConditions().front(), deaf};
  sim::Course straight;
  straight.name = "straight";
  straight.closed = false;
  straight.waypoints = {{0, 0}, {40, 0}};
  p.courses = {s.eval.course, straight};
  p.aside = {false, true};
  const Robustness r = RobustnessStudy(s, p, pool);
  EXPECT_EQ(r.conditions, (std::vector<std::string>{"noise 2%", "left gain 0.05"}));
  ASSERT_EQ(r.rows.size(), 1u);
  ASSERT_EQ(r.rows[0].cells.size(), 2u);
  for (const auto& by_course : r.rows[0].cells) {
    ASSERT_EQ(by_course.size(), 2u);
    for (const auto& cell : by_course) {
      EXPECT_EQ(cell.followers, 2);
      EXPECT_EQ(cell.turn_reversals_per_min.size(), 2u);
    }
  }
  EXPECT_EQ(r.rows[0].cells[0][0].held, 2);
  EXPECT_EQ(r.rows[0].cells[0][1].held, 2);
  EXPECT_LT(r.rows[0].cells[1][0].held, 2);
  EXPECT_GT(r.rows[0].cells[1][0].lost_events, 0);
  // Each follower gets its own noise.
  EXPECT_NE(r.rows[0].cells[0][0].mean_distance[0], r.rows[0].cells[0][0].mean_distance[1]);

  // A memory too short to learn from is a follower that never held, and says why.
  RobustnessParams q = p;
  q.only = {"principle-parts"};
  q.conditions = {RobustnessConditions().front()};
  q.memory_seconds = 0.1;
  const Robustness none = RobustnessStudy(s, q, pool);
  ASSERT_EQ(none.rows.size(), 1u);
  EXPECT_EQ(none.rows[0].failures.size(), 2u);
  EXPECT_NE(none.rows[0].failures[0].find("noise 2%, seed 1: "), std::string::npos) << none.rows[0].failures[0];
  EXPECT_EQ(none.rows[0].cells[0][0].followers, 2);
  EXPECT_EQ(none.rows[0].cells[0][0].held, 0);

  RobustnessParams bad = p;
  bad.aside = {false};
  EXPECT_THROW(RobustnessStudy(s, bad, pool), std::invalid_argument);
  bad = p;
  bad.conditions[1].loudness = 0;
  try {
    RobustnessStudy(s, bad, pool);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("left gain 0.05"), std::string::npos) << e.what();
  }
  bad = p;
  bad.only = {"no such row"};
  EXPECT_THROW(RobustnessStudy(s, bad, pool), std::invalid_argument);
}

TEST(StudyTest, SpearmanRanksWithTies) {
  EXPECT_DOUBLE_EQ(Spearman({1, 2, 3, 4}, {10, 20, 30, 40}), 1.0);
  EXPECT_DOUBLE_EQ(Spearman({1, 2, 3, 4}, {4, 3, 2, 1}), -1.0);
  EXPECT_NEAR(Spearman({1, 2, 2, 3}, {1, 2, 3, 4}), 0.9486833, 1e-6);  // tied ranks share 1.5
  EXPECT_EQ(Spearman({1, 1, 1}, {1, 2, 3}), 0.0);
  EXPECT_THROW(Spearman({1, 2}, {1, 2, 3}), std::invalid_argument);
}

// Parker's fitness biasing, checked: a model fitted to an explored memory of
// a robot with a fouled ear finds the fault and ranks candidate controllers
// more as the robot's own runs do than the matched-ears prior. (On shoal
// study's two laps with the scenario's GA the gap is wide: services/README.md;
// this short noisy course with the library's lighter GA is a case kept aside,
// where it is narrower.)
TEST(StudyTest, TheFittedModelRanksControllersMoreAsTheRobotDoesThanThePrior) {
  const StudySetup s = SmallSetup();
  ThreadPool pool(2);
  ModelRankParams p;
  p.generations = 200;
  p.explore = true;
  for (const double left : {0.5, 0.3}) {
    p.left_gain = left;
    const ModelRank r = RankModels(s, p, pool);
    SCOPED_TRACE("left gain " + std::to_string(left) + ": fitted " + r.fitted.Text() + ", rho prior " +
                 std::to_string(r.rho_prior) + " fitted " + std::to_string(r.rho_fitted));
    ASSERT_EQ(r.candidates.size(), 10u);
    EXPECT_NEAR(r.fitted.left_gain / r.fitted.right_gain, left, 0.1);
    EXPECT_EQ(r.prior.left_gain, 1.0);
    EXPECT_GT(r.rho_fitted, 0.0);
    EXPECT_GT(r.rho_fitted, r.rho_prior);
  }
  // Deterministic for its seed, whatever the thread count.
  ThreadPool one(1);
  p.left_gain = 0.5;
  EXPECT_EQ(RankModels(s, p, one).rho_fitted, RankModels(s, p, pool).rho_fitted);
}

TEST(StudyTest, ModelRankRefusesBadParametersByName) {
  ModelRankParams p;
  p.candidate_gains = {0.5, 0.7};
  EXPECT_THROW(p.Validate(), std::invalid_argument);  // no matched ears among them
  p = {};
  p.left_gain = 0;
  try {
    p.Validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("left_gain"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace shoal::study
