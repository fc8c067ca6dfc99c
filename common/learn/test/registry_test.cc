#include "common/learn/registry.h"

#include <gtest/gtest.h>

#include <set>

#include "common/base/rng.h"
#include "common/control/explorers.h"
#include "common/evaluate/explore.h"

namespace shoal::learn {
namespace {

bool SameSet(const TrainingSet& a, const TrainingSet& b) {
  if (a.history != b.history || a.reading_size != b.reading_size || a.examples.size() != b.examples.size()) return false;
  for (size_t i = 0; i < a.examples.size(); ++i) {
    const auto &x = a.examples[i], &y = b.examples[i];
    if (x.window != y.window || x.action != y.action || x.negative != y.negative || x.set != y.set ||
        x.mirrored != y.mirrored || x.rewarded != y.rewarded || x.reward != y.reward)
      return false;
  }
  return true;
}

TEST(RegistryTest, NamesAreUniqueAndFoundAndUnknownNamesListTheKnown) {
  std::set<std::string> names;
  for (const Learner& l : Learners()) {
    EXPECT_TRUE(names.insert(l.name).second) << l.name;
    EXPECT_EQ(&FindLearner(l.name), &l);
    EXPECT_FALSE(l.description.empty()) << l.name;
    EXPECT_TRUE(l.validate && (l.input == LearnerInput::kSimModel ? l.grow_in_sim != nullptr : l.build != nullptr)) << l.name;
  }
  try {
    FindLearner("hebbian");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'hebbian'"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("cluster-graph"), std::string::npos);
  }
  EXPECT_EQ(LearnerNames(LearnerInput::kMemory),
            (std::vector<std::string>{"reactive", "principle-parts", "sensor-prediction", "cluster-graph"}));
  EXPECT_EQ(LearnerNames(LearnerInput::kTeacherSamples), std::vector<std::string>{"onboard-estimation"});
  EXPECT_EQ(JoinNames({"a", "b", "c"}), "a, b or c");
}

// The registry adds nothing of its own to a set: each learner's is what the
// learner's own function makes with its defaults.
TEST(RegistryTest, BuildSetIsTheLearnersOwnSetAtItsDefaults) {
  const auto m = evaluate::PurposefulMemory(40);
  const LearnInput in{m};
  EXPECT_TRUE(SameSet(BuildSet(FindLearner("reactive"), in, {}).set, ReactiveSet(m, {})));
  EXPECT_TRUE(SameSet(BuildSet(FindLearner("principle-parts"), in, {}).set, PrincipleSet(m, {})));
  EXPECT_TRUE(SameSet(BuildSet(FindLearner("sensor-prediction"), in, {}).set, SensorPredictionSet(m, {})));
  const BuiltSet g = BuildSet(FindLearner("cluster-graph"), in, {});
  EXPECT_TRUE(SameSet(g.set, ClusterGraphSet(m, {})));
  ASSERT_TRUE(g.graph.has_value());
  EXPECT_GT(g.graph->nodes.size(), 1u);
  EXPECT_NE(g.summary.find("clusters"), std::string::npos);
  EXPECT_NE(g.parameters.find("situation_length=6"), std::string::npos);
}

TEST(RegistryTest, MirrorSwitchReachesEveryLearner) {
  const auto m = evaluate::PurposefulMemory(40);
  LearnerParams off;
  off.mirror = false;
  for (const std::string& name : LearnerNames(LearnerInput::kMemory)) {
    const TrainingSet with = BuildSet(FindLearner(name), {m}, {}).set;
    const TrainingSet without = BuildSet(FindLearner(name), {m}, off).set;
    size_t mirrored = 0;
    for (const auto& e : without.examples) mirrored += e.mirrored;
    EXPECT_EQ(mirrored, 0u) << name;
    // Sensor prediction mirrors its codebook, not its examples: the set may keep its size.
    if (name != "sensor-prediction") {
      EXPECT_LT(without.examples.size(), with.examples.size()) << name;
    }
  }
}

TEST(RegistryTest, BuildSetValidatesTheLearnersParameters) {
  const auto m = evaluate::PurposefulMemory(10);
  LearnerParams p;
  p.reactive.threshold = 1.5;
  EXPECT_THROW(BuildSet(FindLearner("reactive"), {m}, p), std::invalid_argument);
  // Another learner's bad setting is not this learner's business.
  EXPECT_NO_THROW(BuildSet(FindLearner("principle-parts"), {m}, p));
  p = {};
  p.cluster_graph.rbf_threshold = 0;
  EXPECT_THROW(BuildSet(FindLearner("cluster-graph"), {m}, p), std::invalid_argument);
}

TEST(RegistryTest, OptionsSetWhatTheyGetAndTheirDefaultsAreTheStructs) {
  const LearnerParams defaults;
  std::set<std::string> flags;
  for (const LearnerOption& o : LearnerOptions()) {
    EXPECT_TRUE(flags.insert(o.flag).second) << o.flag;
    for (const auto& l : o.learners) EXPECT_NO_THROW(FindLearner(l)) << o.flag;
    LearnerParams p;
    const double v = o.kind == LearnerOption::Kind::kFlag ? 1 : o.kind == LearnerOption::Kind::kInt ? 7 : 0.37;
    o.set(p, v);
    for (const auto& l : o.learners.empty() ? std::vector<std::string>{""} : o.learners)
      EXPECT_EQ(o.get(p, l), v) << o.flag << " " << l;
  }
  auto find = [](const std::string& flag) -> const LearnerOption& {
    for (const auto& o : LearnerOptions())
      if (o.flag == flag) return o;
    throw std::runtime_error(flag);
  };
  EXPECT_EQ(find("--situation-length").DefaultText(), "(default 4; cluster graph 6)");
  EXPECT_EQ(find("--stride").DefaultText(), "(default 4)");
  EXPECT_EQ(find("--threshold").DefaultText(), "(default 0.2)");
  EXPECT_EQ(find("--no-mirror").DefaultText(), "");
  LearnerParams p;
  find("--one-action-windows").set(p, 1);
  EXPECT_FALSE(p.cluster_graph.path_steps);
  find("--dropping-any-action").set(p, 0);
  EXPECT_FALSE(p.principle_parts.dropping_any_action);
  EXPECT_TRUE(defaults.cluster_graph.path_steps && defaults.principle_parts.dropping_any_action && defaults.mirror);
}

TEST(RegistryTest, LearnFollowerGrowsWithProvenanceAndRefusesAnEmptySet) {
  const auto m = evaluate::PurposefulMemory(40);
  ThreadPool pool(2);
  const Learner& l = FindLearner("reactive");
  GrowParams gp = l.grow;
  gp.ga.population = 10;
  gp.ga.generations = 5;
  gp.ga.seed = 9;
  const Learned r = LearnFollower(l, {m, nullptr, "mem.pb"}, {}, gp, pool);
  EXPECT_EQ(r.provenance.learner, "reactive");
  EXPECT_EQ(r.provenance.seed, 9u);
  EXPECT_NE(r.provenance.parameters.find("threshold=0.2"), std::string::npos);
  EXPECT_NE(r.provenance.parameters.find("fitness=per-class mirror=1 population=10 generations=5"), std::string::npos);
  EXPECT_EQ(r.provenance.fitness, r.grown.score);
  // A memory of one action throughout gives the reactive learner nothing.
  std::vector<memory::SensorActionPair> still(200);
  for (size_t i = 0; i < still.size(); ++i) {
    still[i].tick = i;
    still[i].left = still[i].right = 0.5;
    still[i].intensity = 1;
  }
  try {
    LearnFollower(l, {still, nullptr, "still.pb"}, {}, gp, pool);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("still.pb: no training examples", 0), 0u) << e.what();
  }
  // Principle parts on a level drowned in 6 % ear noise says what it would need.
  Rng rng(3);
  for (auto& p : still) {
    p.left = 0.5 * (1 + 0.06 * rng.Normal());
    p.right = 0.5 * (1 + 0.06 * rng.Normal());
    p.intensity = 0.5 * (p.left + p.right);
  }
  try {
    LearnFollower(FindLearner("principle-parts"), {still, nullptr, "noisy.pb"}, {}, gp, pool);
    FAIL();
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("noisy.pb: no training examples"), std::string::npos) << what;
    EXPECT_NE(what.find("I's noise is about "), std::string::npos) << what;  // 4.2 % drawn, 3.5 % estimated from 200 pairs
    EXPECT_NE(what.find("--noise-z 2 smooths the trend over 23 pairs"), std::string::npos) << what;
  }
}

TEST(RegistryTest, TeacherLearnerWarnsOfAMemoryNotRecordedByATeacher) {
  const auto m = evaluate::PurposefulMemory(10);
  memory::MemoryHeader h;
  h.controller = "purposeful";
  const Learner& l = FindLearner("onboard-estimation");
  const BuiltSet b = BuildSet(l, {m, &h, "m.pb"}, {});
  const auto w = InputWarnings(l, {m, &h, "m.pb"}, b.set, true);
  ASSERT_FALSE(w.empty());
  EXPECT_EQ(w.front().rfind("m.pb was recorded under 'purposeful', not by a teacher", 0), 0u) << w.front();
  h.controller = "teach";
  for (const auto& s : InputWarnings(l, {m, &h, "m.pb"}, b.set, true)) EXPECT_EQ(s.find("not by a teacher"), std::string::npos);
}

TEST(RegistryTest, FitnessNamesRoundTrip) {
  EXPECT_EQ(ParseFitness(FitnessName(Fitness::kFraction)), Fitness::kFraction);
  EXPECT_EQ(ParseFitness(FitnessName(Fitness::kPercentPerClass)), Fitness::kPercentPerClass);
  EXPECT_EQ(FitnessName(Fitness::kReward), "reward");
  EXPECT_THROW(ParseFitness("reward"), std::invalid_argument);
}

}  // namespace
}  // namespace shoal::learn

namespace shoal::learn {
namespace {

TEST(ParseSettings, TakesLearnerOptionsAndTheGa) {
  const Learner& cg = FindLearner("cluster-graph");
  const Settings s = ParseSettings(cg, "situation-length=8 one-action-windows population=40 stall=7 hidden=3", 9);
  EXPECT_EQ(s.params.cluster_graph.situation_length, 8);
  EXPECT_FALSE(s.params.cluster_graph.path_steps);
  EXPECT_EQ(s.grow.ga.population, 40);
  EXPECT_EQ(s.grow.ga.stall_generations, 7);
  EXPECT_EQ(s.grow.hidden, 3);
  EXPECT_EQ(s.grow.ga.seed, 9u);
  const Settings d = ParseSettings(cg, "", 1);
  EXPECT_EQ(d.params, LearnerParams{});
  EXPECT_EQ(d.grow.ga.population, cg.grow.ga.population);
  EXPECT_FALSE(ParseSettings(FindLearner("reactive"), "no-mirror", 1).params.mirror);
  const Settings b = ParseSettings(FindLearner("reactive"), "balance=0.5 restarts=3", 1);
  EXPECT_EQ(b.grow.class_balance, 0.5);
  EXPECT_EQ(b.grow.restarts, 3);
}

TEST(ParseSettings, NamesTheKeyThatIsWrong) {
  const Learner& r = FindLearner("reactive");
  for (const auto& [text, words] : std::vector<std::pair<std::string, std::string>>{
           {"colour=3", "'colour': not a setting of any learner"},
           {"situation-length=4", "'situation-length': not a setting of reactive"},
           {"threshold=x", "'threshold': expected a number, got 'x'"},
           {"population=1", "'population': expected 2..1000000"},
           {"step=2.5", "'step': expected an integer"},
           {"step=-5.2e35", "'step': expected an integer within +-2000000000"},  // found by fuzzing
           {"positives-only=2", "'positives-only': expected no value, 0 or 1"},
           {"restarts=0", "'restarts': expected 1..64"},
           {"restarts=65", "'restarts': expected 1..64"},
           {"balance=nan", "'balance': expected"},
           {"balance=1.5", "'balance': expected 0 to 1"},
           {"fitness=share balance=0.5", "'balance': weighs the classes of the per-class fitness only, not share"}}) {
    try {
      ParseSettings(r, text, 1);
      ADD_FAILURE() << text;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  }
  // The chapter-3 GA of ga-sim has no classes and no restarts: refused, not ignored.
  EXPECT_THROW(ParseSettings(FindLearner("ga-sim"), "restarts=2", 1), std::invalid_argument);
  EXPECT_THROW(ParseSettings(FindLearner("ga-sim"), "balance=0.5", 1), std::invalid_argument);
  for (const char* text : {"start-distance-max=-1", "start-distance-max=101", "start-distance-max=nan"}) {
    try {
      ParseSettings(FindLearner("ga-sim"), text, 1);
      ADD_FAILURE() << text;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("'start-distance-max'"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(ParseSettings(FindLearner("ga-sim"), "start-distance-max=5", 1).params.sim_model.start_distance_max, 5);
  // Only ga-sim has it.
  EXPECT_THROW(ParseSettings(FindLearner("reactive"), "start-distance-max=5", 1), std::invalid_argument);
}

}  // namespace
}  // namespace shoal::learn

namespace shoal::learn {
namespace {

std::vector<memory::SensorActionPair> Heard(double left_gain, double noise, uint64_t seed) {
  Rng rng(seed);
  std::vector<memory::SensorActionPair> pairs;
  for (uint64_t t = 0; t < 2000; ++t) {
    // A leader that swings from side to side, symmetric on average.
    const double bearing = 0.6 * std::sin(static_cast<double>(t) * 2 * M_PI / 500);  // 4 whole swings
    const double l = 0.3 * (1 + 0.5 * std::sin(bearing)) * left_gain * (1 + noise * rng.Normal());
    const double r = 0.3 * (1 - 0.5 * std::sin(bearing)) * (1 + noise * rng.Normal());
    pairs.push_back({.left = l, .intensity = 0.5 * (l + r), .right = r, .speed = 1.2, .tick = t});
  }
  return pairs;
}

TEST(RobotModel, FitsAFouledEarAndTheNoise) {
  const RobotModel healthy = FitRobotModel(Heard(1.0, 0.0, 1));
  EXPECT_NEAR(healthy.left_gain, 1.0, 0.02);
  EXPECT_NEAR(healthy.right_gain, 1.0, 0.02);
  EXPECT_EQ(healthy.sensor_noise, 0.0);
  const RobotModel fouled = FitRobotModel(Heard(0.5, 0.0, 1));
  EXPECT_NEAR(fouled.left_gain, 0.5, 0.02);
  EXPECT_EQ(fouled.right_gain, 1.0);
  const RobotModel noisy = FitRobotModel(Heard(1.0, 0.04, 2));
  EXPECT_NEAR(noisy.sensor_noise, 0.04, 0.01);
  EXPECT_EQ(noisy.pairs, 2000u);
  // Too little to go on: the prior.
  RobotModel prior;
  prior.left_gain = 0.7;
  const auto few = Heard(0.5, 0, 1);
  EXPECT_EQ(FitRobotModel(std::span(few).first(50), prior), prior);
}

}  // namespace
}  // namespace shoal::learn
