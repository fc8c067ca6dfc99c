#include "tools/shoal/launch.h"

#include <gtest/gtest.h>

#include <algorithm>

namespace shoal::cli {
namespace {

bool Has(const std::vector<std::string>& argv, const std::vector<std::string>& seq) {
  return std::search(argv.begin(), argv.end(), seq.begin(), seq.end()) != argv.end();
}

TEST(LaunchPlanTest, WorldConsoleThenRobotsInGroupsOnOneDomain) {
  LaunchOptions o;
  o.out_dir = "/tmp/run";
  o.dds = "fastdds";
  o.robot_dds = "cyclonedds";
  const auto plan = PlanProcesses(o, 10, 4, 17, "/bin/x", "/tmp/run/scenario.txtpb", "/tmp/run/world.json");
  ASSERT_EQ(plan.size(), 2u + 3u);  // robots 1-4, 5-8, 9
  EXPECT_EQ(plan[0].name, "world");
  EXPECT_EQ(plan[0].argv[0], "/bin/x/shoal-world");
  EXPECT_TRUE(Has(plan[0].argv, {"--report", "/tmp/run/world.json"}));
  EXPECT_TRUE(Has(plan[0].argv, {"--dds", "fastdds"}));
  EXPECT_EQ(plan[1].name, "console");
  EXPECT_TRUE(Has(plan[1].argv, {"--autopilot"}));
  EXPECT_EQ(plan[2].name, "robot-1-4");
  EXPECT_EQ(plan[3].name, "robot-5-8");
  EXPECT_EQ(plan[4].name, "robot-9");
  EXPECT_TRUE(Has(plan[4].argv, {"--ids", "9"}));
  EXPECT_TRUE(Has(plan[4].argv, {"--dds", "cyclonedds"}));  // the robots' own vendor wins
  for (const auto& p : plan) {
    EXPECT_TRUE(Has(p.argv, {"--domain", "17"})) << p.name;
    EXPECT_TRUE(Has(p.argv, {"--scenario", "/tmp/run/scenario.txtpb"})) << p.name;
    EXPECT_EQ(p.log, "/tmp/run/" + p.name + ".log");
  }
}

TEST(LaunchPlanTest, KeyboardConsoleRunsInTheTerminalAndMemoriesAreSaved) {
  LaunchOptions o;
  o.out_dir = "/tmp/run";
  o.keyboard = true;
  o.save_memories = true;
  o.rt_priority = 5;
  const auto plan = PlanProcesses(o, 2, 1, 0, "/b", "s.txtpb", "w.json");
  ASSERT_EQ(plan.size(), 3u);
  EXPECT_EQ(plan[1].log, "");
  EXPECT_FALSE(Has(plan[1].argv, {"--autopilot"}));
  EXPECT_TRUE(Has(plan[2].argv, {"--save-memory", "/tmp/run/memory-robot{id}.pb"}));
  EXPECT_TRUE(Has(plan[2].argv, {"--rt-priority", "5"}));
  EXPECT_FALSE(Has(plan[0].argv, {"--dds"}));  // no vendor given: each process's default
}

}  // namespace
}  // namespace shoal::cli

namespace shoal::cli {
namespace {

TEST(LaunchPlanTest, ARecorderStartsFirstOnTheSameDomainWithTheObserversIdentity) {
  LaunchOptions o;
  o.out_dir = "/tmp/run";
  o.dds = "fastdds";
  o.record = "/tmp/s.rec";
  o.record_topics = {"sensor", "action"};
  o.security = "/keys";
  const auto plan = PlanProcesses(o, 3, 1, 9, "/b", "s.txtpb", "w.json");
  ASSERT_EQ(plan.size(), 1u + 2u + 2u);
  EXPECT_EQ(plan[0].name, "recorder");
  EXPECT_EQ(plan[0].argv[0], "/b/shoal");
  EXPECT_EQ(plan[0].argv[1], "record");
  EXPECT_TRUE(Has(plan[0].argv, {"-o", "/tmp/s.rec", "--force", "--topics", "sensor,action"}));
  EXPECT_TRUE(Has(plan[0].argv, {"--domain", "9"}));
  EXPECT_TRUE(Has(plan[0].argv, {"--dds", "fastdds"}));
  EXPECT_TRUE(Has(plan[0].argv, {"--enclave", "observer"}));
  EXPECT_EQ(plan[1].name, "world");
  EXPECT_FALSE(Has(plan[1].argv, {"--enclave", "observer"}));
}

}  // namespace
}  // namespace shoal::cli
