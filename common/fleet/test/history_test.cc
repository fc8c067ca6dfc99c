#include "common/fleet/history.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace shoal::fleet {
namespace {

HistoryEvent Ev(std::string event, uint32_t robot, uint64_t version, uint64_t request = 0, std::string instance = "r1",
                std::string utc = "2026-01-01T00:00:00Z") {
  HistoryEvent e;
  e.event = std::move(event);
  e.robot = robot;
  e.version = version;
  e.request = request;
  e.instance = std::move(instance);
  e.who = "robot " + std::to_string(robot);
  e.utc = std::move(utc);
  e.where = "h:" + std::to_string(version);
  return e;
}

// A clean anytime loop: pushed v1, asked, acknowledged after spooling, got
// v2 for the request, kept it.
std::vector<HistoryEvent> Clean() {
  return {Ev("start", 3, 0), Ev("sent", 3, 1), Ev("applied", 3, 1), Ev("uploaded", 3, 0, 77), Ev("spooled", 3, 0, 77),
          Ev("acked", 3, 0, 77), Ev("sent", 3, 2, 77), Ev("applied", 3, 2, 77), Ev("ended", 3, 0, 77), Ev("kept", 3, 2)};
}

TEST(CheckHistory, ACleanLoopPasses) {
  const HistoryVerdict v = CheckHistory(Clean());
  EXPECT_TRUE(v.ok()) << v.violations.front();
  EXPECT_EQ(v.robots, 1u);
  EXPECT_EQ(v.requests, 1u);
  EXPECT_EQ(v.applied, 2u);
}

TEST(CheckHistory, TheWorldsGoneAndTheRobotsRefusedReadingsAreCountedNotJudged) {
  std::vector<HistoryEvent> h = Clean();
  HistoryEvent gone = Ev("gone", 3, 0);
  gone.who = "world";
  h.push_back(gone);
  h.push_back(Ev("reading_refused", 3, 2));
  h.push_back(Ev("reading_refused", 3, 2));
  const HistoryVerdict v = CheckHistory(h);
  EXPECT_TRUE(v.ok()) << v.violations.front();
  EXPECT_EQ(v.gone, 1u);
  EXPECT_EQ(v.refused_readings, 2u);
}

TEST(CheckHistory, AVersionNoOneSentIsCaught) {
  auto h = Clean();
  h.push_back(Ev("applied", 3, 9));
  const HistoryVerdict v = CheckHistory(h);
  ASSERT_EQ(v.violations.size(), 1u);
  EXPECT_NE(v.violations[0].find("applied v9, which no one sent it"), std::string::npos) << v.violations[0];
}

TEST(CheckHistory, VersionsThatGoBackAreCaught) {
  auto h = Clean();
  h.push_back(Ev("applied", 3, 1));  // back to v1 in the same process
  const HistoryVerdict v = CheckHistory(h);
  ASSERT_FALSE(v.ok());
  EXPECT_NE(v.violations[0].find("versions must increase"), std::string::npos) << v.violations[0];
}

TEST(CheckHistory, ARestartedRobotBelowWhereItWasIsCaughtAndOneAtItIsNot) {
  auto h = Clean();
  h.push_back(Ev("start", 3, 0, 0, "r2", "2026-01-01T00:01:00Z"));
  h.push_back(Ev("applied", 3, 2, 0, "r2", "2026-01-01T00:01:01Z"));  // the newest again: fine
  EXPECT_TRUE(CheckHistory(h).ok());
  EXPECT_EQ(CheckHistory(h).restarts, 1u);
  // Against the highest of every earlier process, not only the one before.
  auto third = h;
  third.push_back(Ev("applied", 3, 1, 0, "r3", "2026-01-01T00:02:01Z"));
  EXPECT_FALSE(CheckHistory(third).ok());
  auto bad = Clean();
  bad.push_back(Ev("applied", 3, 1, 0, "r2", "2026-01-01T00:01:01Z"));
  const HistoryVerdict v = CheckHistory(bad);
  ASSERT_EQ(v.violations.size(), 1u);
  EXPECT_NE(v.violations[0].find("restarted at v1, below the v2"), std::string::npos) << v.violations[0];
}

TEST(CheckHistory, AnAcknowledgementWithoutASpoolIsCaught) {
  auto h = Clean();
  h.erase(h.begin() + 4);  // no "spooled"
  const HistoryVerdict v = CheckHistory(h);
  ASSERT_EQ(v.violations.size(), 1u);
  EXPECT_NE(v.violations[0].find("no worker recorded spooling it"), std::string::npos) << v.violations[0];
}

TEST(CheckHistory, TwoControllersForOneRequestAreCaught) {
  auto h = Clean();
  h.push_back(Ev("sent", 3, 3, 77));
  const HistoryVerdict v = CheckHistory(h);
  ASSERT_EQ(v.violations.size(), 1u);
  EXPECT_NE(v.violations[0].find("one request, two controllers"), std::string::npos) << v.violations[0];
  auto twice = Clean();
  twice.push_back(Ev("sent", 3, 2, 77));  // the same version again (a second worker ran it too): fine
  EXPECT_TRUE(CheckHistory(twice).ok());
}

TEST(CheckHistory, ARequestThatNeverEndsOrEndsTwiceIsCaught) {
  auto h = Clean();
  h.erase(h.begin() + 8);  // no "ended"
  EXPECT_FALSE(CheckHistory(h).ok());
  EXPECT_TRUE(CheckHistory(h, /*open_ok=*/true).ok());
  auto twice = Clean();
  twice.push_back(Ev("ended", 3, 0, 77));
  const HistoryVerdict v = CheckHistory(twice);
  ASSERT_EQ(v.violations.size(), 1u);
  EXPECT_NE(v.violations[0].find("ended 2 times"), std::string::npos) << v.violations[0];
}

TEST(History, WrittenEventsReadBackAndATornLastLineIsSkipped) {
  const std::string path = (std::filesystem::temp_directory_path() / ("history_test_" + std::to_string(getpid()))).string();
  std::filesystem::remove(path);
  {
    HistoryLog log(path, "robot 3", "host:1:2");
    for (const HistoryEvent& e : Clean()) {
      HistoryEvent w = e;
      w.who.clear();
      w.instance.clear();
      log.Record(w);
    }
  }
  {
    std::ofstream out(path, std::ios::app);
    out << "{\"event\":\"appl";  // a kill mid-line
  }
  {
    // A restart appends: the cut line is ended first and stays one bad line.
    HistoryLog again(path, "robot 3", "host:1:9");
    HistoryEvent st;
    st.event = "start";
    again.Record(st);
  }
  {
    std::ofstream out(path, std::ios::app);
    out << "{\"event\":\"appl";  // and a second kill mid-line
  }
  int torn = -1;
  const auto back_all = ReadHistory(path, &torn);
  EXPECT_EQ(torn, 2);
  ASSERT_EQ(back_all.size(), Clean().size() + 1);
  EXPECT_EQ(back_all.back().event, "start");
  const std::vector<HistoryEvent> back(back_all.begin(), back_all.end() - 1);
  ASSERT_EQ(back.size(), Clean().size());
  EXPECT_EQ(back[2].event, "applied");
  EXPECT_EQ(back[2].who, "robot 3");
  EXPECT_EQ(back[2].instance, "host:1:2");
  EXPECT_EQ(back[7].request, 77u);
  EXPECT_EQ(back[7].where, path + ":8");
  EXPECT_TRUE(CheckHistory(back).ok());
  {
    std::ofstream out(path, std::ios::app);
    out << "\n{\"event\": 5}\n";
  }
  try {
    ReadHistory(path);
    FAIL() << "a bad line should throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(path + ":"), std::string::npos) << e.what();
  }
  // A missing folder is made; one that cannot be (a file is in the way) is an error.
  const std::string nested = path + ".d/events/robot.jsonl";
  { HistoryLog made(nested, "x", "y"); }
  EXPECT_TRUE(std::filesystem::exists(nested));
  std::filesystem::remove_all(path + ".d");
  EXPECT_THROW(HistoryLog(path + "/h", "x", "y"), std::runtime_error);  // `path` is a file
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace shoal::fleet
