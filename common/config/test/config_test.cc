#include "common/config/config.h"

#include <gtest/gtest.h>

namespace shoal::config {
namespace {

std::string TrainError(const std::string& text) {
  proto::Scenario s;
  try {
    const Source src = ParseText(text, "s.txtpb", &s);
    ToTrainParams(s.train(), src.Nested(s, "train"));
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

std::string FormationError(const std::string& text) {
  proto::Scenario s;
  try {
    const Source src = ParseText(text, "s.txtpb", &s);
    const Source f = src.Nested(s, "formation");
    ToFormationParams(s.formation(), f);
    if (s.formation().has_course()) LoadCourse(s.formation().course(), ".");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ConfigTest, EmbeddedDemoScenarioLoads) {
  proto::Scenario s;
  const Source src = ParseText(EmbeddedDemoScenario(), "demo", &s);
  const train::TrainParams t = ToTrainParams(s.train(), src.Nested(s, "train"));
  EXPECT_EQ(t.ga.population, 30);
  EXPECT_FALSE(t.task.sim.collisions) << "two-robot training defaults to no collisions";
  const formation::FormationParams f = ToFormationParams(s.formation(), src.Nested(s, "formation"));
  EXPECT_TRUE(f.sim.collisions) << "formations default to collisions on";
  EXPECT_EQ(f.robots, 10);
  const sim::Course c = LoadCourse(s.formation().course(), ".");
  EXPECT_EQ(c.waypoints.size(), 4u);
}

TEST(ConfigTest, DissertationDefaultsWhenFieldsAreLeftOut) {
  proto::Scenario s;
  const Source src = ParseText("train { }", "s", &s);
  const train::TrainParams t = ToTrainParams(s.train(), src.Nested(s, "train"));
  EXPECT_EQ(t.ga.generations, 200);
  EXPECT_DOUBLE_EQ(t.ga.mutation_rate, 0.3);
  EXPECT_EQ(t.task.min_steps, 180);
  EXPECT_EQ(t.task.max_steps, 360);
  EXPECT_DOUBLE_EQ(t.task.sim.top_speed, 1.8);
  EXPECT_DOUBLE_EQ(t.task.sim.dt, 0.02);
  EXPECT_DOUBLE_EQ(t.task.start_distance, 1.0);
}

// One source for defaults: a section left empty gives exactly what the
// library's default-constructed parameters are, so a scenario and a program
// that never reads one run the same.
TEST(ConfigTest, EmptySectionsGiveTheLibrariesDefaults) {
  proto::Scenario s;
  const Source src = ParseText("learn { } formation { sim { } }", "s", &s);
  EXPECT_TRUE(ToLearnerParams(s.learn(), src.Nested(s, "learn")) == learn::LearnerParams{});
  EXPECT_TRUE(ToSimParams(s.formation().sim(), /*collisions_default=*/true, src) == sim::SimParams{});
  // Exploring is the one place whose world defaults to no collisions (a
  // lone robot and its source), the config's collisions_default says so.
  evaluate::ExploreParams explore;
  explore.sim.collisions = false;
  EXPECT_TRUE(ToExploreParams(s.explore(), src.Nested(s, "explore")) == explore);
  EXPECT_TRUE(ToDeliberatorParams(s.anytime(), src.Nested(s, "anytime")) == anytime::DeliberatorParams{});
  // The registry's options start from the same defaults.
  const learn::LearnerParams dflt;
  for (const auto& o : learn::LearnerOptions())
    for (const auto& l : o.learners) EXPECT_EQ(o.get(dflt, l), o.get(ToLearnerParams(s.learn(), src), l)) << o.flag;
}

TEST(ConfigTest, LearnSectionSetsEachLearnerAndRefusesOutOfRangeValuesWithTheirLine) {
  proto::Scenario s;
  const Source src = ParseText("learn {\n mirror: false\n cluster_graph { rbf_threshold: 0.8 path_steps: false }\n"
                               " reactive { step: 12 }\n}\n", "s", &s);
  const learn::LearnerParams p = ToLearnerParams(s.learn(), src.Nested(s, "learn"));
  EXPECT_FALSE(p.mirror);
  EXPECT_DOUBLE_EQ(p.cluster_graph.rbf_threshold, 0.8);
  EXPECT_FALSE(p.cluster_graph.path_steps);
  EXPECT_EQ(p.reactive.step, 12);
  EXPECT_EQ(p.principle_parts, learn::PrincipleParams{});
  proto::Scenario bad;
  const Source bsrc = ParseText("learn {\n  reactive {\n    threshold: 1.5\n  }\n}\n", "bad.txtpb", &bad);
  try {
    ToLearnerParams(bad.learn(), bsrc.Nested(bad, "learn"));
    FAIL();
  } catch (const ConfigError& e) {
    // The line and column of the field itself.
    EXPECT_EQ(std::string(e.what()).rfind("bad.txtpb:3:5: threshold = 1.5", 0), 0u) << e.what();
  }
}

TEST(ConfigTest, AnytimeAndEventsAreCheckedWithTheirLine) {
  proto::Scenario s;
  Source src = ParseText("anytime {\n  enabled: true\n  probation_s: 0\n}\n", "a.txtpb", &s);
  try {
    ToDeliberatorParams(s.anytime(), src.Nested(s, "anytime"));
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("a.txtpb:3:3: probation_s", 0), 0u) << e.what();
  }
  s.Clear();
  src = ParseText("anytime { learner: \"gradient\" }", "a.txtpb", &s);
  EXPECT_THROW(ToDeliberatorParams(s.anytime(), src.Nested(s, "anytime")), ConfigError);
  s.Clear();
  src = ParseText("formation {\n robots: 6\n events { at_s: 120 robot: 5 left_gain: 0.5 }\n}\n", "e.txtpb", &s);
  const formation::FormationParams f = ToFormationParams(s.formation(), src.Nested(s, "formation"));
  ASSERT_EQ(f.events.size(), 1u);
  EXPECT_EQ(f.events[0].robot, 5);
  EXPECT_EQ(f.events[0].left_gain, 0.5);
  EXPECT_FALSE(f.events[0].right_gain);
  s.Clear();
  src = ParseText("formation {\n robots: 5\n events { at_s: 120 robot: 5 left_gain: 0.5 }\n}\n", "e.txtpb", &s);
  try {
    ToFormationParams(s.formation(), src.Nested(s, "formation"));
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("robot = 5: expected a follower, 1..4"), std::string::npos) << e.what();
  }
  // A noisier world: every ear, no robot named.
  s.Clear();
  src = ParseText("formation {\n robots: 5\n events { at_s: 60 sensor_noise: 0.1 }\n}\n", "e.txtpb", &s);
  const formation::FormationParams noisy = ToFormationParams(s.formation(), src.Nested(s, "formation"));
  ASSERT_EQ(noisy.events.size(), 1u);
  EXPECT_EQ(noisy.events[0].sensor_noise, 0.1);
  s.Clear();
  src = ParseText("formation {\n robots: 5\n events { at_s: 60 sensor_noise: 1.5 }\n}\n", "e.txtpb", &s);
  try {
    ToFormationParams(s.formation(), src.Nested(s, "formation"));
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("sensor_noise = 1.500000: expected 0 <= noise < 1"), std::string::npos) << e.what();
  }
}

TEST(ConfigTest, UnknownFieldNamesLineAndField) {
  const std::string e = TrainError("train {\n  ga { populaton: 30 }\n}\n");
  EXPECT_NE(e.find("s.txtpb:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("populaton"), std::string::npos) << e;
}

TEST(ConfigTest, OutOfRangeValuesNameLineAndField) {
  std::string e = TrainError("train {\n  ga {\n    population: 1\n  }\n}\n");
  EXPECT_NE(e.find("s.txtpb:3:5: population = 1: expected >= 2"), std::string::npos) << e;
  e = TrainError("train { ga {\n elite_fraction: 1.5 } }");
  EXPECT_NE(e.find("s.txtpb:2:2: elite_fraction"), std::string::npos) << e;
  e = TrainError("train {\n sim {\n  sensor_offset_m: 7 } }");
  EXPECT_NE(e.find("s.txtpb:3:3: sensor_offset_m"), std::string::npos) << e;
  EXPECT_NE(e.find("0.25..5"), std::string::npos) << e;
  e = FormationError("formation {\n  minutes: -2\n}");
  EXPECT_NE(e.find("s.txtpb:2:3: minutes"), std::string::npos) << e;
  e = TrainError("train {\n min_steps: 400\n max_steps: 300 }");
  EXPECT_NE(e.find("s.txtpb:2:2: min_steps"), std::string::npos) << e;
}

TEST(ConfigTest, TypeErrorsComeFromTheParser) {
  const std::string e = TrainError("train { ga { population: \"many\" } }");
  EXPECT_NE(e.find("s.txtpb:1:"), std::string::npos) << e;
}

TEST(ConfigTest, CourseWithOneWaypointIsRefusedWithItsLine) {
  proto::Course c;
  try {
    const Source src = ParseText("name: \"short\"\nwaypoint { x: 0 y: 0 }\n", "c.txtpb", &c);
    ToCourse(c, src);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("c.txtpb:2:1: waypoint"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("expected at least 2"), std::string::npos) << e.what();
  }
}

TEST(ConfigTest, EveryBuiltInCourseLoads) {
  for (const char* name : {"two_lap", "zigzag_gentle", "zigzag_sharp", "figure_eight", "straight_speeds", "tight_loop",
                           "wide_loop", "aside_hairpins", "aside_pentagon"}) {
    SCOPED_TRACE(name);
    const sim::Course c = LoadCourse(name, ".");
    EXPECT_EQ(c.name, name);
    EXPECT_GE(c.waypoints.size(), 2u);
  }
  EXPECT_TRUE(LoadCourse("figure_eight", ".").crosses_itself);
  const sim::Course s = LoadCourse("straight_speeds", ".");
  EXPECT_EQ(s.segment_speed, (std::vector<double>{0.6, 1.5, 0.3, 1.7, 1.0, 1.0}));
}

TEST(ConfigTest, AWaypointsSpeedIsItsSegmentsAndTheRestTakeTheCourses) {
  proto::Course c;
  const Source src = ParseText("name: \"s\" speed_mps: 0.9\nwaypoint { x: 0 y: 0 speed_mps: 1.5 }\nwaypoint { x: 5 y: 0 }\n"
                               "waypoint { x: 9 y: 0 }\nclosed: false\n", "c.txtpb", &c);
  const sim::Course k = ToCourse(c, src);
  EXPECT_EQ(k.segment_speed, (std::vector<double>{1.5, 0, 0}));
  EXPECT_EQ(k.SpeedFrom(0), 1.5);
  EXPECT_EQ(k.SpeedFrom(1), 0.9);
  try {
    const Source bad = ParseText("name: \"b\"\nwaypoint { x: 0 y: 0 speed_mps: -1 }\nwaypoint { x: 5 y: 0 }\n", "b.txtpb", &c);
    ToCourse(c, bad);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("b.txtpb"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("waypoint 0 speed_mps"), std::string::npos) << e.what();
  }
}

TEST(ConfigTest, MissingCourseFileIsNamed) {
  const std::string e = FormationError("formation { course: \"no/such/course.txtpb\" }");
  EXPECT_NE(e.find("no/such/course.txtpb"), std::string::npos) << e;
}

// A scenario names its session's keystore relative to its own folder, so
// that a scenario and its keys move together; the field's place is kept for
// the error when the folder is missing (checked where it is taken).
TEST(ConfigTest, KeystoreIsFoundFromTheScenariosFolderWithItsLine) {
  proto::Scenario s;
  const std::string scenario = "/srv/site/fleet.txtpb";
  Source src = ParseText("distributed {\n  security: \"keys\" }", scenario, &s);
  DistributedParams d = ToDistributedParams(s.distributed(), src.Nested(s, "distributed"));
  EXPECT_EQ(d.security, "/srv/site/keys");
  EXPECT_EQ(d.security_where, "/srv/site/fleet.txtpb:2:3");
  src = ParseText("distributed { security: \"../other/keys/\" }", scenario, &s);
  EXPECT_EQ(ToDistributedParams(s.distributed(), src.Nested(s, "distributed")).security, "/srv/other/keys/");
  src = ParseText("distributed { security: \"/etc/shoal/keys\" }", scenario, &s);
  EXPECT_EQ(ToDistributedParams(s.distributed(), src.Nested(s, "distributed")).security, "/etc/shoal/keys");
  src = ParseText("distributed { }", scenario, &s);
  EXPECT_EQ(ToDistributedParams(s.distributed(), src.Nested(s, "distributed")).security, "");
}

}  // namespace
}  // namespace shoal::config
