// The observer's experiments as protocols (common/study/observer_studies):
// calibration on seeds of their own, the tallies over the scored seeds, a
// given memory for every seed, and errors that name the memory.
#include "common/study/observer_studies.h"

#include <gtest/gtest.h>

#include "common/evaluate/explore.h"
#include "common/observer/test/small_line.h"

namespace shoal::study {
namespace {

using observer::fixtures::Classic;
using observer::fixtures::SmallLine;

TEST(DetectionStudyTest, BothRulesAreSetWithinTheAlarmBudgetOnSeedsOfTheirOwnAndTheTalliesAddUp) {
  const observer::DetectionParams p = SmallLine();
  const sim::LeaderPlan plan;
  const auto factory = [&](uint64_t) { return Classic(p.formation.sim); };
  DetectionStudyParams sp;
  sp.first_seed = 3;
  sp.seeds = 2;
  sp.calibration_seeds = 2;
  const DetectionStudy d = RunDetectionStudy(p, plan, factory, sp);
  EXPECT_EQ(d.calibration_first, 1003u);
  EXPECT_LE(d.calibration_surprise_alarms, 0);
  // The goal rule's most sensitive setting within the budget; when even its
  // least sensitive raises alarms on these seeds, that one (0).
  if (d.calibration_goal_alarms > 0) {
    EXPECT_EQ(d.low_fraction, 0);
  }
  EXPECT_NE(d.low_fraction, d.default_low_fraction);
  ASSERT_EQ(d.quiet.size(), 2u);
  ASSERT_EQ(d.faulty.size(), 2u);
  int both = 0, quiet_goal = 0, quiet_surprise = 0;
  for (size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(d.faulty[k].seed, 3 + k);
    EXPECT_EQ(d.quiet[k].seed, 3 + k);
    EXPECT_TRUE(d.faulty[k].fault);
    EXPECT_FALSE(d.quiet[k].fault);
    both += d.faulty[k].goal_delay_s && d.faulty[k].surprise_delay_s;
    quiet_goal += static_cast<int>(d.quiet[k].goal_alarm_ticks.size());
    quiet_surprise += d.quiet[k].surprise_alarms_before;
  }
  EXPECT_EQ(static_cast<int>(d.leads.size()), both);
  EXPECT_LE(d.surprise_first + d.goal_first, 2);
  EXPECT_EQ(d.quiet_goal_alarms, quiet_goal);
  EXPECT_EQ(d.quiet_surprise_alarms, quiet_surprise);
  EXPECT_DOUBLE_EQ(d.window_s, 150 - 100 - 6);
  // A threshold given is used as it is; the goal rule left uncalibrated keeps its own.
  sp.threshold = 0.5;
  sp.calibrate_goal = false;
  sp.seeds = 1;
  const DetectionStudy given = RunDetectionStudy(p, plan, factory, sp);
  EXPECT_EQ(given.threshold, 0.5);
  EXPECT_EQ(given.low_fraction, given.default_low_fraction);
  sp.seeds = 0;
  EXPECT_THROW(RunDetectionStudy(p, plan, factory, sp), std::invalid_argument);
}

TEST(TrapStudyTest, EachSeedHasItsOwnObserverUnlessAMemoryIsGivenAndTheCountsAreTheRuns) {
  observer::TrapParams tp;
  tp.seconds = 30;
  ObserverStudyParams sp;
  sp.graph.log_intensity_decades = 3;
  sp.first_seed = 1;
  sp.seeds = 2;
  const TrapStudy t = RunTrapStudy(tp, sp);
  ASSERT_EQ(t.runs.size(), 2u);
  int greedy = 0, guided = 0;
  for (const auto& r : t.runs) {
    EXPECT_GT(r.clusters, 0u);
    greedy += r.greedy.escaped;
    guided += r.guided.escaped;
  }
  EXPECT_EQ(t.greedy_escaped, greedy);
  EXPECT_EQ(t.guided_escaped, guided);
  EXPECT_EQ(static_cast<int>(t.guided_times_s.size()), guided);
  // The same seeds, the same runs.
  const TrapStudy again = RunTrapStudy(tp, sp);
  for (size_t k = 0; k < 2; ++k) EXPECT_EQ(again.runs[k].guided.time_s, t.runs[k].guided.time_s);
  // One memory for every seed: one graph.
  sp.memory = evaluate::PurposefulMemory(100, 7);
  sp.memory_name = "given.mem";
  const TrapStudy one = RunTrapStudy(tp, sp);
  EXPECT_EQ(one.runs[0].clusters, one.runs[1].clusters);
  sp.memory->resize(3);
  try {
    RunTrapStudy(tp, sp);
    FAIL() << "built an observer from 3 pairs";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("given.mem: ", 0), 0u) << e.what();
  }
}

TEST(WallStudyTest, ClassicLogicAloneIsCountedOnEverySeedAndAGivenMemoryThatGivesNoGraphIsNamed) {
  ObserverStudyParams sp;
  sp.first_seed = 2;
  sp.seeds = 2;
  const WallStudy w = RunWallStudy(sp);
  ASSERT_EQ(w.runs.size(), 2u);
  int greedy = 0, guided = 0;
  for (const auto& r : w.runs) {
    EXPECT_FALSE(r.open.crossed);  // no wall, no echo to draw it
    greedy += r.greedy.crossed;
    EXPECT_EQ(r.guided.has_value(), r.no_graph.empty());
    if (r.guided) guided += r.guided->crossed;
  }
  EXPECT_EQ(w.greedy_reached, greedy);
  EXPECT_EQ(w.guided_reached, guided);
  sp.memory = std::vector<memory::SensorActionPair>(2);
  sp.memory_name = "short.mem";
  EXPECT_THROW(
      {
        try {
          RunWallStudy(sp);
        } catch (const std::invalid_argument& e) {
          EXPECT_EQ(std::string(e.what()).rfind("short.mem: ", 0), 0u) << e.what();
          throw;
        }
      },
      std::invalid_argument);
}

TEST(PostulateStudyTest, ThreeCutsEachWithAndWithoutPostulatesOverTheSeeds) {
  evaluate::EvaluationParams ep;
  ep.course.name = "rectangle";
  ep.course.waypoints = {{0, 30}, {60, 30}, {60, 0}, {0, 0}};
  ep.record = false;
  ObserverStudyParams sp;
  sp.seeds = 2;
  const std::vector<PostulateRow> rows = RunPostulateStudy(ep, sp);
  ASSERT_EQ(rows.size(), 6u);
  const char* cuts[] = {"whole", "no right turns", "never near (louder half dropped)"};
  for (size_t i = 0; i < rows.size(); ++i) {
    const PostulateRow& r = rows[i];
    EXPECT_EQ(r.memory, cuts[i / 2]);
    EXPECT_EQ(r.postulates, i % 2 == 1);
    EXPECT_EQ(static_cast<int>(r.mean_distance.size()) + r.no_graph, 2);
    EXPECT_LE(r.held, 2 - r.no_graph);
    if (r.postulates) continue;
    for (double t : r.ticks_on_postulated) EXPECT_EQ(t, 0) << r.memory;  // nothing postulated to be on
  }
}

}  // namespace
}  // namespace shoal::study
