// The recorder and the player (services/record) on the in-memory transport:
// which topics a replay plays, a session recorded as it arrives, and a
// lockstep replay into a stand-in robot that answers, checked against the
// recorded actions.
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <thread>

#include "common/base/test/wait_until.h"
#include "common/record/recording.h"
#include "common/record/samples.h"
#include "services/record/player.h"
#include "services/record/recorder.h"
#include "services/record/topic_list.h"

namespace shoal::record {
namespace {

namespace topics = transport::topics;

std::unique_ptr<transport::Participant> Bus(int domain, const char* name) {
  return transport::Participant::Create({transport::Backend::kInMemory, domain, name});
}

std::string TempPath(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("shoal-record-service-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

// What the stand-in robot answers to a reading: a function of the reading
// alone, as a deterministic controller's action is.
msg::ActionCommand AnswerTo(const msg::SensorReading& r) {
  msg::ActionCommand a;
  a.robot_id = r.robot_id;
  a.tick = r.tick;
  a.kind = msg::ActionKind::kContinuous;
  a.turn = r.left - r.right;
  a.speed = 0.1 * static_cast<double>(r.tick);
  return a;
}

msg::SensorReading Reading(uint32_t robot, uint64_t tick) {
  msg::SensorReading r;
  r.robot_id = robot;
  r.tick = tick;
  r.left = 0.25 * static_cast<double>(tick);
  r.right = 0.5;
  r.source = msg::SensorSource::kSim;
  return r;
}

// Robots 1 and 2 over `ticks` ticks: readings and their recorded answers,
// 20 ms apart; robot 2's answer at tick `odd_tick` is not what AnswerTo gives.
void WriteSession(const std::string& path, uint64_t ticks, uint64_t odd_tick) {
  RecordingWriter w(path, MakeHeader({{"shoal/sensor", msg::TypeId::kSensorReading},
                                      {"shoal/action", msg::TypeId::kActionCommand}}),
                    true);
  for (uint64_t k = 0; k < ticks; ++k)
    for (uint32_t id = 1; id <= 2; ++id) {
      const auto t = static_cast<int64_t>(k) * 20'000'000;
      w.Add(0, t, Reading(id, k));
      msg::ActionCommand a = AnswerTo(Reading(id, k));
      a.received_ns = 1000 + t;  // the robot's clock: set aside by the check
      if (id == 2 && k == odd_tick) a.speed += 1;
      w.Add(1, t + 1'000'000, a);
    }
  w.Close();
}

// A robot process hosting `ids`: ready at once, answers every reading it
// hears, and keeps what it heard.
class StandInRobot {
 public:
  StandInRobot(int domain, std::set<uint32_t> ids) : bus_(Bus(domain, "robot")), ids_(std::move(ids)) {
    thread_ = std::jthread([this](std::stop_token stop) { Run(stop); });
  }
  std::vector<msg::SensorReading> heard() {
    std::lock_guard lock(mu_);
    return heard_;
  }

 private:
  void Run(std::stop_token stop) {
    auto status = bus_->CreateWriter(topics::kRobotStatus);
    auto actions = bus_->CreateWriter(topics::kAction);
    auto readings = bus_->CreateReader(topics::kSensor);
    while (!stop.stop_requested()) {
      for (uint32_t id : ids_) {
        msg::RobotStatus s;
        s.robot_id = id;
        s.has_assignment = true;
        s.controller = "network";
        status.Write(s);
      }
      readings.ForEach([&](const msg::SensorReading& r) {
        if (!ids_.count(r.robot_id)) return;
        actions.Write(AnswerTo(r));
        std::lock_guard lock(mu_);
        heard_.push_back(r);
      });
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  std::unique_ptr<transport::Participant> bus_;
  std::set<uint32_t> ids_;
  std::mutex mu_;
  std::vector<msg::SensorReading> heard_;
  std::jthread thread_;
};

// Readings of `path` only, as `shoal replay --topics sensor` plays them.
PlayerOptions Readings(const std::string& path) {
  PlayerOptions o;
  o.file = path;
  o.topics = {"shoal/sensor"};
  return o;
}

TEST(ChooseTopicsTest, PlaysTheRobotsRecordedInputsUnlessTopicsAreNamed) {
  const std::set<std::string> recorded{"shoal/sensor", "shoal/action", "shoal/formation", "shoal/pose"};
  EXPECT_EQ(ChooseTopics(recorded, {}, false, false, false, "f.rec"),
            (std::vector<std::string>{"shoal/sensor", "shoal/formation"}));
  // A secure replay's identity may publish readings and the clock only.
  EXPECT_EQ(ChooseTopics(recorded, {}, true, false, false, "f.rec"), (std::vector<std::string>{"shoal/sensor"}));
  EXPECT_EQ(ChooseTopics(recorded, {"shoal/pose"}, false, false, false, "f.rec"),
            (std::vector<std::string>{"shoal/pose"}));
}

TEST(ChooseTopicsTest, RefusesWhatItCannotPlayNamingTheTopic) {
  const std::set<std::string> recorded{"shoal/sensor", "shoal/action", "shoal/pose"};
  const auto message = [&](const std::vector<std::string>& requested, bool listens, bool step) {
    try {
      ChooseTopics(recorded, requested, false, listens, step, "f.rec");
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  EXPECT_EQ(message({"shoal/formation"}, false, false), "--topics shoal/formation: f.rec has no samples of it");
  EXPECT_EQ(message({"shoal/action"}, false, false), "(accepted)");
  EXPECT_EQ(message({"shoal/sensor", "shoal/action"}, true, false),
            "--topics shoal/action: --step and --check listen to the robots on it; leave it out of what is played");
  EXPECT_EQ(message({"shoal/pose"}, false, true), "--step: paces by the sensor topic, which is not replayed");
  EXPECT_THROW(ChooseTopics({"shoal/pose"}, {}, false, false, false, "f.rec"), std::invalid_argument);
}

TEST(ResolveTopicsTest, TakesShortAndFullNamesAndAllOnceEach) {
  EXPECT_EQ(ResolveTopics({"sensor", "shoal/sensor", "action"}),
            (std::vector<std::string>{"shoal/sensor", "shoal/action"}));
  const auto all = ResolveTopics({"pose", "all"});
  EXPECT_EQ(all.size(), AllTopics().size());
  EXPECT_EQ(all.front(), "shoal/pose");
  try {
    ResolveTopics({"sound"}, "--record-topics");
    FAIL() << "accepted an unknown topic";
  } catch (const std::invalid_argument& e) {
    // Every topic the recorder knows is offered, the batch topics too.
    EXPECT_NE(std::string(e.what()).find("--record-topics sound: expected one of sensor, action,"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("sensor_batch, action_batch, or all"), std::string::npos) << e.what();
  }
}

TEST(CompareActionsTest, SetsAsideTheRobotsClockAndCountsEachWayToDiffer) {
  const msg::ActionCommand a = AnswerTo(Reading(1, 3)), b = AnswerTo(Reading(1, 4));
  std::map<TickKey, std::string> recorded{{{1, 3}, Encode(a)}, {{1, 4}, Encode(b)}, {{1, 5}, Encode(b)}};
  msg::ActionCommand a_later = a, b_other = b;
  a_later.received_ns = 77;
  a_later.answered_ns = 78;
  b_other.turn += 1e-12;
  const std::map<TickKey, msg::ActionCommand> answers{{{1, 3}, a_later}, {{1, 4}, b_other}, {{2, 3}, a}};
  const CheckResult c = CompareActions(recorded, answers);
  EXPECT_EQ(c.recorded, 3u);
  EXPECT_EQ(c.same, 1u);
  EXPECT_EQ(c.differ, 1u);
  EXPECT_EQ(c.missing, 1u);
  EXPECT_EQ(c.extra, 1u);
  ASSERT_EQ(c.differences.size(), 1u);
  EXPECT_EQ(c.differences[0].rfind("robot 1 tick 4:\n  recorded ", 0), 0u) << c.differences[0];
  EXPECT_FALSE(c.passed());
  EXPECT_TRUE(CompareActions({{{1, 3}, Encode(a)}}, answers).passed());
  EXPECT_FALSE(CompareActions({}, answers).passed());  // nothing compared is no pass
}

TEST(RecordedActionsTest, KeepsTheWantedRobotsAndRefusesARecordingWithoutActions) {
  const std::string path = TempPath("actions.rec");
  WriteSession(path, 4, 99);
  EXPECT_EQ(RecordedActions(path, {}).size(), 8u);
  const auto one = RecordedActions(path, {2});
  ASSERT_EQ(one.size(), 4u);
  EXPECT_EQ(one.begin()->first, (TickKey{2, 0}));
  RecordingWriter w(TempPath("readings.rec"), MakeHeader({{"shoal/sensor", msg::TypeId::kSensorReading}}), true);
  w.Add(0, 0, Reading(1, 0));
  w.Close();
  EXPECT_THROW(RecordedActions(TempPath("readings.rec"), {}), std::invalid_argument);
}

TEST(PlayerTest, ALockstepReplayGetsTheRecordedAnswersAndFindsTheOneThatDiffers) {
  const std::string path = TempPath("session.rec");
  WriteSession(path, 6, 4);
  StandInRobot robot(31, {1, 2});
  auto bus = Bus(31, "replay");
  PlayerOptions o = Readings(path);
  o.step = o.check = true;
  o.match_wait_s = 5;
  o.answer_wait_s = 2;  // a loaded machine (or a sanitizer build) is slow, not lossy: no re-sends
  const ReplayResult r = Replay(o, *bus, {});
  EXPECT_EQ(r.played, 12u);
  EXPECT_EQ(r.readings, 12u);
  EXPECT_EQ(r.unanswered, 0u);
  EXPECT_EQ(r.ungated, 0u);
  EXPECT_EQ(r.undecodable, 0u);
  EXPECT_FALSE(r.cut);
  ASSERT_TRUE(r.check);
  EXPECT_EQ(r.check->same, 11u);
  EXPECT_EQ(r.check->differ, 1u);
  ASSERT_EQ(r.check->differences.size(), 1u);
  EXPECT_EQ(r.check->differences[0].rfind("robot 2 tick 4:", 0), 0u) << r.check->differences[0];
  // The readings went out as from microphones, each once.
  const auto heard = robot.heard();
  EXPECT_EQ(heard.size(), 12u);
  for (const auto& h : heard) EXPECT_EQ(h.source, msg::SensorSource::kHardware);
}

TEST(PlayerTest, ARobotThatNeverBecomesReadyIsPlayedToWithoutWaitingAndCounted) {
  const std::string path = TempPath("deaf.rec");
  WriteSession(path, 5, 99);
  StandInRobot robot(32, {1});  // robot 2 is hosted by no one
  auto bus = Bus(32, "replay");
  PlayerOptions o = Readings(path);
  o.step = o.check = true;
  o.match_wait_s = 0.3;
  std::vector<std::string> said;
  o.say = [&](const std::string& line) { said.push_back(line); };
  const ReplayResult r = Replay(o, *bus, {});
  EXPECT_EQ(r.readings, 10u);
  EXPECT_EQ(r.ungated, 1u);
  EXPECT_EQ(r.unanswered, 5u);  // robot 2's readings, none re-sent
  EXPECT_EQ(r.resent, 0u);
  ASSERT_TRUE(r.check);
  EXPECT_EQ(r.check->same, 5u);
  EXPECT_EQ(r.check->missing, 5u);
  ASSERT_EQ(said.size(), 1u);
  EXPECT_EQ(said[0], "robot 2 has no assignment and controller after 0.29999999999999999 s; playing anyway, "
                     "without waiting for it");
  // Only robot 1's: with --robots the replay plays and checks it alone.
  o.robots = {1};
  const ReplayResult one = Replay(o, *bus, {});
  EXPECT_EQ(one.readings, 5u);
  ASSERT_TRUE(one.check);
  EXPECT_TRUE(one.check->passed());
}

TEST(PlayerTest, PacesAsRecordedScaledByTheRate) {
  const std::string path = TempPath("paced.rec");
  WriteSession(path, 11, 99);  // readings over 200 ms of recording
  StandInRobot robot(33, {1, 2});
  auto bus = Bus(33, "replay");
  PlayerOptions o = Readings(path);
  o.match_wait_s = 1;
  o.rate = 1;
  const ReplayResult as_recorded = Replay(o, *bus, {});
  o.rate = 2;
  const ReplayResult r = Replay(o, *bus, {});
  EXPECT_EQ(r.played, 22u);
  EXPECT_NEAR(r.recording_s, 0.2, 1e-9);
  EXPECT_EQ(r.ungated, 0u);
  // Never early; late only by the machine's load, which slows both alike.
  EXPECT_GE(r.seconds - r.waited_s, 0.1);
  EXPECT_GE(as_recorded.seconds - as_recorded.waited_s, 0.2);
  EXPECT_LT(r.seconds - r.waited_s, as_recorded.seconds - as_recorded.waited_s);
}

TEST(PlayerTest, ASampleThatDoesNotDecodeIsSkippedCountedAndNamed) {
  const std::string path = TempPath("bad.rec");
  {
    RecordingWriter w(path, MakeHeader({{"shoal/sensor", msg::TypeId::kSensorReading}}), true);
    w.Add(0, 0, Reading(1, 0));
    w.Add(0, 1000, std::string_view("\xff\xff\xff"));
    w.Add(0, 2000, Reading(1, 1));
    w.Close();
  }
  auto bus = Bus(34, "replay");
  auto listener = Bus(34, "listener");
  auto sensor = listener->CreateReader(topics::kSensor);
  PlayerOptions o = Readings(path);
  o.rate = 0;
  o.match_wait_s = 0.1;  // no robot hosts robot 1: its first reading waits that long
  const ReplayResult r = Replay(o, *bus, {});
  EXPECT_EQ(r.ungated, 1u);
  EXPECT_EQ(r.played, 2u);
  EXPECT_EQ(r.undecodable, 1u);
  EXPECT_EQ(r.first_bad.rfind("sample 2 (shoal/sensor): ", 0), 0u) << r.first_bad;
}

TEST(RecorderTest, RecordsWhatArrivesUntilASecondAfterTheWorldFinishes) {
  const std::string path = TempPath("recorded.rec");
  std::filesystem::remove(path);
  auto world = Bus(35, "world");
  auto bus = Bus(35, "recorder");
  auto readings = world->CreateWriter(topics::kSensor);
  auto clock = world->CreateWriter(topics::kWorldClock);
  RecorderOptions o;
  o.topics = ResolveTopics({"sensor", "world_clock"});
  o.out = path;
  o.until_finished = true;
  o.seconds = 20;  // if the world's end never comes, the test fails rather than hangs
  o.note = "a test";
  std::atomic<bool> matched{false};
  std::thread play([&] {
    if (!testing::WaitUntil([&] { return readings.matched() > 0 && clock.matched() > 0; })) return;
    for (uint64_t k = 0; k < 50; ++k) readings.Write(Reading(1, k));
    msg::WorldClock c;
    c.tick = 50;
    c.state = msg::WorldState::kFinished;
    clock.Write(c);
    matched = true;
  });
  const RecorderResult r = RecordSession(o, *bus, {});
  play.join();
  EXPECT_TRUE(matched) << "the recorder's readers never matched";
  EXPECT_EQ(r.samples, 51u);
  EXPECT_GE(r.seconds, 1.0);
  EXPECT_LT(r.seconds, 20.0) << "it did not stop a second after the world finished";
  RecordingReader back(path);
  EXPECT_EQ(back.header().note(), "a test");
  EXPECT_EQ(back.header().dds(), "memory");
  Sample s;
  uint64_t n = 0;
  while (back.Next(&s)) ++n;
  EXPECT_EQ(n, 51u);
  // A second recording over it is refused, and the first is kept.
  EXPECT_THROW(RecordSession(o, *bus, {}), std::runtime_error);
  EXPECT_TRUE(std::filesystem::exists(path));
}

}  // namespace
}  // namespace shoal::record
