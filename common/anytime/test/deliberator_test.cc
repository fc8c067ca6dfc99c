#include "common/anytime/deliberator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace shoal::anytime {
namespace {

constexpr double kDt = 0.02;

DeliberatorParams Enabled() {
  DeliberatorParams p;
  p.enabled = true;
  p.warmup_s = 1;
  p.low_fraction = 0.5;
  p.low_s = 2;
  p.record_s = 3;
  p.farm_timeout_s = 4;
  p.probation_s = 5;
  p.settle_s = 1;
  return p;
}

// Feeds `level` for `seconds`, returning the first step that is not kNone (and its tick).
struct Feed {
  Deliberator& d;
  uint64_t tick = 0;
  std::pair<Step, uint64_t> Run(double level, double seconds) {
    const uint64_t end = tick + static_cast<uint64_t>(seconds / kDt + 0.5);
    while (tick < end) {
      const Step s = d.OnReading(tick, level, level);
      ++tick;
      if (s != Step::kNone) return {s, tick - 1};
    }
    return {Step::kNone, tick};
  }
};

TEST(GoalMetric, FollowsTheLevelAndItsTrend) {
  GoalMetric g({.smoothing_s = 0.5, .trend_s = 0.5}, kDt);
  for (int i = 0; i < 500; ++i) g.Add(0.4, 0.2);
  EXPECT_NEAR(g.level(), 0.3, 1e-9);
  EXPECT_NEAR(g.trend(), 0.0, 1e-6);
  for (int i = 0; i < 500; ++i) g.Add(0.3 + 0.01 * i * kDt, 0.3 + 0.01 * i * kDt);  // rising 0.01 per s
  EXPECT_NEAR(g.trend(), 0.01, 1e-3);
}

TEST(Deliberator, DisabledOnlyWatches) {
  DeliberatorParams p = Enabled();
  p.enabled = false;
  Deliberator d(p, kDt);
  Feed f{d};
  EXPECT_EQ(f.Run(0.0, 60).first, Step::kNone);
  EXPECT_EQ(d.phase(), Phase::kWatching);
  d.Applied(f.tick, true);
  EXPECT_EQ(d.phase(), Phase::kWatching);  // no probation when it may not roll back
}

// The level smoothed over 1 s falls from 0.6 toward 0.2 (never below the
// absolute 0.08); the failure is noticed low_s = 2 s after it crosses half
// its reference.
TEST(Deliberator, NoticesALevelBelowHalfItsReferenceAfterItsDuration) {
  Deliberator d(Enabled(), kDt);
  Feed f{d};
  EXPECT_EQ(f.Run(0.6, 10).first, Step::kNone);
  EXPECT_NEAR(d.reference(), 0.6, 1e-6);
  const uint64_t drop = f.tick;
  auto [step, at] = f.Run(0.2, 10);
  EXPECT_EQ(step, Step::kNoticed);
  // Below 0.3 after ln(0.4 / 0.1) = 1.39 s.
  EXPECT_GE(at, drop + 69 + 100 - 2);
  EXPECT_LE(at, drop + 69 + 100 + 2);
  EXPECT_EQ(d.phase(), Phase::kRecording);
  EXPECT_GE(d.record_start_tick(), drop);
  EXPECT_LT(d.record_start_tick(), at);
  EXPECT_NE(d.last_reason().find("x its reference"), std::string::npos) << d.last_reason();
}

TEST(Deliberator, NoticesALevelBelowTheAbsoluteLine) {
  DeliberatorParams p = Enabled();
  p.low_fraction = 0;  // the absolute rule only
  Deliberator d(p, kDt);
  Feed f{d};
  f.Run(0.3, 10);
  const uint64_t drop = f.tick;
  auto [step, at] = f.Run(0.05, 10);
  EXPECT_EQ(step, Step::kNoticed);
  // Below 0.08 after ln(0.25 / 0.03) = 2.12 s.
  EXPECT_GE(at, drop + 106 + 100 - 2);
  EXPECT_LE(at, drop + 106 + 100 + 2);
}

TEST(Deliberator, ASlowChangeIsTheNewNormalNotAFailure) {
  Deliberator d(Enabled(), kDt);
  Feed f{d};
  f.Run(0.6, 10);
  // Down to a third over 10 minutes: the reference (30 s) keeps up, 30 s x
  // the slope behind.
  for (int i = 0; i < 30000; ++i) {
    const double level = 0.6 - 0.4 * i / 30000.0;
    ASSERT_EQ(d.OnReading(f.tick++, level, level), Step::kNone) << i;
  }
  EXPECT_NEAR(d.reference(), 0.2 + 30 * 0.4 / 600, 0.005);
}

TEST(Deliberator, NoticesALostLeaderSoonerThanALowLevel) {
  DeliberatorParams p = Enabled();
  p.low_s = 30;
  Deliberator d(p, kDt);
  Feed f{d};
  f.Run(0.3, 10);
  auto [step, at] = f.Run(0.0, 10);
  EXPECT_EQ(step, Step::kNoticed);
  EXPECT_NE(d.last_reason().find("leader lost"), std::string::npos) << d.last_reason();
}

TEST(Deliberator, IgnoresALowLevelDuringWarmUp) {
  DeliberatorParams p = Enabled();
  p.warmup_s = 20;
  Deliberator d(p, kDt);
  Feed f{d};
  auto [step, at] = f.Run(0.0, 30);
  EXPECT_EQ(step, Step::kNoticed);
  EXPECT_EQ(at, 1000u);  // the first tick after the warm-up: it had been failing all along
}

TEST(Deliberator, AnotherRulesNoticeStartsARecordingOnlyWhileWatching) {
  Deliberator d(Enabled(), kDt);
  Feed f{d};
  f.Run(0.3, 0.5);
  EXPECT_EQ(d.Notice(f.tick, "surprised"), Step::kNone);  // still warming up
  f.Run(0.3, 5);
  ASSERT_EQ(d.Notice(f.tick, "surprised"), Step::kNoticed);
  EXPECT_EQ(d.phase(), Phase::kRecording);
  EXPECT_EQ(d.record_start_tick(), f.tick);
  EXPECT_EQ(d.last_reason(), "surprised");
  EXPECT_EQ(d.Notice(f.tick + 1, "again"), Step::kNone);  // recording already
  auto [ask, at] = f.Run(0.3, 10);
  EXPECT_EQ(ask, Step::kAsk);  // on as after a goal failure
  DeliberatorParams off = Enabled();
  off.enabled = false;
  Deliberator quiet(off, kDt);
  Feed g{quiet};
  g.Run(0.3, 5);
  EXPECT_EQ(quiet.Notice(g.tick, "surprised"), Step::kNone);
}

TEST(Deliberator, RecordsThenAsksThenLearnsOnboardWhenTheFarmIsSilent) {
  Deliberator d(Enabled(), kDt);
  Feed f{d};
  f.Run(0.3, 5);
  auto [noticed, t0] = f.Run(0.0, 10);
  ASSERT_EQ(noticed, Step::kNoticed);
  auto [ask, t1] = f.Run(0.0, 10);
  ASSERT_EQ(ask, Step::kAsk);
  EXPECT_EQ(t1 - t0, 150u);  // record_s = 3
  d.Asked(t1);
  EXPECT_EQ(d.phase(), Phase::kAsking);
  auto [onboard, t2] = f.Run(0.0, 10);
  ASSERT_EQ(onboard, Step::kLearnOnboard);
  EXPECT_EQ(t2 - t1, 200u);  // farm_timeout_s = 4
  d.LearningOnboard(t2);
  EXPECT_EQ(f.Run(0.0, 10).first, Step::kNone);  // waits for the result however long
  EXPECT_EQ(d.phase(), Phase::kLearningOnboard);
}

TEST(Deliberator, WithoutFallbackGoesBackToWatching) {
  DeliberatorParams p = Enabled();
  p.onboard_fallback = false;
  Deliberator d(p, kDt);
  Feed f{d};
  f.Run(0.3, 5);
  f.Run(0.0, 10);
  auto [ask, t1] = f.Run(0.0, 10);
  ASSERT_EQ(ask, Step::kAsk);
  d.Asked(t1);
  EXPECT_EQ(f.Run(0.0, 4.1).first, Step::kGaveUp);
  EXPECT_EQ(d.phase(), Phase::kWatching);
}

TEST(Deliberator, GivingUpLeavesAProbationAlone) {
  Deliberator d(Enabled(), kDt);
  Feed f{d};
  f.Run(0.3, 10);
  d.Applied(f.tick, true);
  d.GaveUp(f.tick);  // a late failure of an older request
  EXPECT_EQ(d.phase(), Phase::kProbation);
  d.Reset();
  EXPECT_EQ(d.phase(), Phase::kWaiting);
}

TEST(Deliberator, KeepsABetterControllerAndRollsBackAWorseOne) {
  for (const double after : {0.30, 0.10}) {
    Deliberator d(Enabled(), kDt);
    Feed f{d};
    f.Run(0.3, 5);
    f.Run(0.2, 15);  // the baseline: the 5 s (probation_s) before the switch
    d.Applied(f.tick, true);
    EXPECT_EQ(d.phase(), Phase::kProbation);
    EXPECT_NEAR(d.baseline(), 0.2, 0.01);
    auto [step, at] = f.Run(after, 10);
    EXPECT_EQ(step, after > 0.2 ? Step::kKeep : Step::kRollBack) << d.last_reason();
    EXPECT_EQ(d.phase(), Phase::kWatching);
  }
}

TEST(Deliberator, AnAnswerIsJudgedAgainstWhatTheOldControllerDidSinceTheFailure) {
  DeliberatorParams p = Enabled();
  p.probation_s = 10;
  Deliberator d(p, kDt);
  Feed f{d};
  f.Run(0.3, 20);
  auto [noticed, t0] = f.Run(0.01, 10);  // the leader lost
  ASSERT_EQ(noticed, Step::kNoticed);
  auto [ask, t1] = f.Run(0.01, 10);
  ASSERT_EQ(ask, Step::kAsk);
  d.Asked(t1);
  f.Run(0.01, 1);
  d.Applied(f.tick, true);
  EXPECT_LT(d.baseline(), 0.02);  // not the 0.3 of before the failure
  // Lost at the switch: no instant roll-back; a little better is kept.
  EXPECT_EQ(f.Run(0.015, 15).first, Step::kKeep) << d.last_reason();
}

TEST(Deliberator, RollsBackAtOnceWhenTheLevelFallsFarBelowItsBaseline) {
  DeliberatorParams p = Enabled();
  p.probation_s = 60;
  Deliberator d(p, kDt);
  Feed f{d};
  f.Run(0.6, 70);
  const uint64_t applied = f.tick;
  d.Applied(applied, true);
  auto [step, at] = f.Run(0.2, 60);  // a third of before, above every absolute line
  EXPECT_EQ(step, Step::kRollBack);
  EXPECT_NE(d.last_reason().find("on probation, below 0.5"), std::string::npos) << d.last_reason();
  EXPECT_LE(at - applied, 69u + 100u + 2u);  // below 0.3 after 1.39 s, then low_s = 2 s
}

TEST(Deliberator, AControllerTakingOverAFailingRobotIsJudgedAtTheEnd) {
  // At the switch the level is below low_level: at 0.03 still above the
  // lost line (the lost rule would roll back at once), at 0.015 below the
  // baseline's low_fraction (the other early rule would).
  for (const double at_switch : {0.03, 0.015}) {
    DeliberatorParams p = Enabled();
    p.probation_s = 10;
    Deliberator d(p, kDt);
    Feed f{d};
    f.Run(0.3, 20);
    auto [noticed, t0] = f.Run(0.05, 10);  // the leader slipping away, not yet lost
    ASSERT_EQ(noticed, Step::kNoticed);
    auto [ask, t1] = f.Run(0.05, 10);
    ASSERT_EQ(ask, Step::kAsk);
    d.Asked(t1);
    f.Run(at_switch, 3);  // falling on while the answer comes
    const uint64_t applied = f.tick;
    d.Applied(applied, true);
    ASSERT_GT(d.baseline(), 0.03);
    ASSERT_LT(d.baseline(), 0.06);
    // Further down, the leader lost for 6 s while the new controller turns
    // the robot round; then it finds the leader: kept on its probation's mean.
    EXPECT_EQ(f.Run(0.01, 6).first, Step::kNone) << at_switch << ": " << d.last_reason();
    auto [step, at] = f.Run(0.3, 20);
    EXPECT_EQ(step, Step::kKeep) << at_switch << ": " << d.last_reason();
    EXPECT_EQ(at - applied, 500u);  // probation_s = 10: the end, not an early verdict
  }
}

TEST(Deliberator, AControllerTakingOverALevelFarBelowItsBaselineIsJudgedAtTheEnd) {
  // A push by hand while the level is falling: above low_level at the
  // switch but below low_fraction x the baseline, the other half of what
  // "not failing" asks.
  DeliberatorParams p = Enabled();
  p.probation_s = 10;
  Deliberator d(p, kDt);
  Feed f{d};
  f.Run(0.6, 20);
  f.Run(0.1, 3);
  const uint64_t applied = f.tick;
  d.Applied(applied, true);
  ASSERT_GE(d.goal().level(), p.low_level);
  ASSERT_LT(d.goal().level(), p.low_fraction * d.baseline());
  EXPECT_EQ(f.Run(0.1, 4).first, Step::kNone) << d.last_reason();  // twice low_s below the line
  auto [step, at] = f.Run(1.0, 20);  // then better than before the switch
  EXPECT_EQ(step, Step::kKeep) << d.last_reason();
  EXPECT_EQ(at - applied, 500u);
}

TEST(Deliberator, ToleratesASmallDropOnProbation) {
  Deliberator d(Enabled(), kDt);
  Feed f{d};
  f.Run(0.2, 10);
  d.Applied(f.tick, true);
  EXPECT_EQ(f.Run(0.195, 10).first, Step::kKeep);  // 2.5 % worse, tolerance 5 %
}

TEST(Deliberator, RollsBackAtOnceWhenTheLeaderIsLostOnProbation) {
  DeliberatorParams p = Enabled();
  p.probation_s = 20;
  p.goal.smoothing_s = 2;
  p.low_fraction = 0.01;  // the other early rule later than this one
  Deliberator d(p, kDt);
  Feed f{d};
  f.Run(0.3, 10);
  const uint64_t applied = f.tick;
  d.Applied(applied, true);
  auto [step, at] = f.Run(0.0, 30);
  EXPECT_EQ(step, Step::kRollBack);
  EXPECT_NE(d.last_reason().find("leader lost on probation"), std::string::npos) << d.last_reason();
  // The smoothed level is below 0.02 after 2 ln(15) = 5.4 s, then 1 s (lost_s): well inside 20 s.
  EXPECT_LE(at - applied, 325u);
}

TEST(Deliberator, TheFirstControllerNeedsNoProbation) {
  Deliberator d(Enabled(), kDt);
  d.Applied(0, false);
  EXPECT_EQ(d.phase(), Phase::kWaiting);
  Feed f{d};
  f.Run(0.3, 1);
  d.Applied(f.tick, false);
  EXPECT_EQ(d.phase(), Phase::kWatching);
}

TEST(Deliberator, SameReadingsSameSteps) {
  auto run = [] {
    Deliberator d(Enabled(), kDt);
    std::vector<std::pair<uint64_t, Step>> steps;
    for (uint64_t t = 0; t < 3000; ++t) {
      const double level = 0.3 * (1 + std::sin(static_cast<double>(t) * 0.003)) / 2;
      const Step s = d.OnReading(t, level, level * 0.9);
      if (s == Step::kAsk) d.Asked(t);
      if (s == Step::kLearnOnboard) d.Applied(t, true);
      if (s != Step::kNone) steps.emplace_back(t, s);
    }
    return steps;
  };
  const auto a = run();
  EXPECT_FALSE(a.empty());
  EXPECT_EQ(a, run());
}

TEST(DeliberatorParams, RefusesOutOfRangeValuesByName) {
  DeliberatorParams p;
  p.probation_s = 0;
  try {
    p.Validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("anytime.probation_s"), std::string::npos) << e.what();
  }
  p = {};
  p.lost_level = 0.5;  // above low_level
  EXPECT_THROW(p.Validate(), std::invalid_argument);
  EXPECT_THROW(Deliberator(DeliberatorParams{}, 0), std::invalid_argument);
}

}  // namespace
}  // namespace shoal::anytime
