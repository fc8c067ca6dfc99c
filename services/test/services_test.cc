// The services' logic on the in-memory transport: each service runs in a
// thread of this process and the test plays the other participants.
#include <gtest/gtest.h>

#include <atomic>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <thread>

#include "common/base/test/wait_until.h"
#include "common/base/rng.h"
#include "common/fleet/history.h"
#include "common/nn/network.h"
#include "services/common/service.h"
#include "services/robot/robot_service.h"
#include "services/world/world_service.h"

namespace shoal {
namespace {

using namespace std::chrono_literals;
namespace topics = transport::topics;

std::unique_ptr<transport::Participant> Memory(int domain) {
  return transport::Participant::Create({transport::Backend::kInMemory, domain, "test"});
}

using testing::WaitUntil;

msg::Controller Net(uint32_t robot, uint64_t version, nn::NetworkShape shape = {}) {
  Rng rng(version);
  return service::ToWire(nn::Network::Random(shape, rng), {"test", "", 0, 0, "", 0, ""}, robot, version);
}

msg::SensorReading Reading(uint32_t robot, uint64_t tick, double left = 0.2, double right = 0.3) {
  msg::SensorReading s;
  s.robot_id = robot;
  s.tick = tick;
  s.left = left;
  s.right = right;
  s.intensity = 0.5 * (left + right);
  return s;
}

// The test's side of a robot process: what the console and the world publish
// to it, and what they read back.
struct Peer {
  explicit Peer(int domain)
      : p(Memory(domain)),
        formation(p->CreateWriter(topics::kFormation)),
        controllers(p->CreateWriter(topics::kController)),
        sensors(p->CreateWriter(topics::kSensor)),
        actions(p->CreateReader(topics::kAction)),
        status(p->CreateReader(topics::kRobotStatus)) {}
  void Assign(uint32_t robot, int32_t leader) {
    msg::FormationAssignment a;
    a.robot_id = robot;
    a.leader_id = leader;
    formation.Write(a);
  }
  std::unique_ptr<transport::Participant> p;
  transport::Writer<msg::FormationAssignment> formation;
  transport::Writer<msg::Controller> controllers;
  transport::Writer<msg::SensorReading> sensors;
  transport::Reader<msg::ActionCommand> actions;
  transport::Reader<msg::RobotStatus> status;
};

class RobotServiceTest : public ::testing::Test {
 protected:
  void TearDown() override {
    stop_.request_stop();
    for (auto& t : threads_) t.join();
  }
  void Start(robot::RobotOptions o, int domain, int* rc = nullptr) {
    o.claim_wait_s = 0.1;
    o.status_period_s = 0.02;
    o.quiet = true;
    threads_.emplace_back([o, domain, rc, token = stop_.get_token()] {
      auto p = Memory(domain);
      const int r = robot::RobotService(o, *p).Run(token);
      if (rc) *rc = r;
    });
  }
  // The latest status of `robot` that satisfies `pred`.
  template <class Pred>
  bool StatusWhere(transport::Reader<msg::RobotStatus>& r, uint32_t robot, Pred pred, msg::RobotStatus* out) {
    return WaitUntil([&] {
      bool hit = false;
      r.ForEach([&](const msg::RobotStatus& s) {
        if (s.robot_id == robot && pred(s)) {
          *out = s;
          hit = true;
        }
      });
      return hit;
    });
  }
  std::stop_source stop_;
  std::vector<std::thread> threads_;
};

TEST_F(RobotServiceTest, RefusesControllersThatDoNotFitAndKeepsItsOwn) {
  Peer t(1);
  robot::RobotOptions o;
  o.ids = {3};
  Start(o, 1);
  t.Assign(3, 2);
  t.controllers.Write(Net(3, 1));
  msg::RobotStatus s;
  ASSERT_TRUE(StatusWhere(t.status, 3, [](auto& s) { return s.controller_version == 1 && s.has_assignment; }, &s));

  nn::NetworkShape history3;
  history3.inputs = 6;
  history3.history = 3;
  t.controllers.Write(Net(3, 2, history3));
  ASSERT_TRUE(StatusWhere(t.status, 3, [](auto& s) { return s.refused_controllers == 1; }, &s));
  EXPECT_EQ(s.controller_version, 1u);
  EXPECT_NE(s.message.find("refused controller v2: shape 6 in/3 history/2 out does not match"), std::string::npos)
      << s.message;
  EXPECT_NE(s.message.find("keeping network v1"), std::string::npos) << s.message;

  msg::Controller nan = Net(3, 3);
  nan.weights[2] = std::nan("");
  t.controllers.Write(nan);
  ASSERT_TRUE(StatusWhere(t.status, 3, [](auto& s) { return s.refused_controllers == 2; }, &s));
  EXPECT_EQ(s.controller_version, 1u);

  nn::NetworkShape wta;
  wta.outputs = 3;
  wta.output_kind = nn::OutputKind::kWinnerTakeAll;
  t.controllers.Write(Net(3, 4, wta));
  ASSERT_TRUE(StatusWhere(t.status, 3, [](auto& s) { return s.refused_controllers == 3; }, &s));
  EXPECT_NE(s.message.find("refused controller v4"), std::string::npos) << s.message;

  // Still driving with v1.
  t.sensors.Write(Reading(3, 0));
  std::vector<msg::ActionCommand> got;
  ASSERT_TRUE(WaitUntil([&] { return t.actions.Take(got) > 0 || !got.empty(); }));
  EXPECT_EQ(got[0].controller_version, 1u);
  EXPECT_EQ(got[0].kind, msg::ActionKind::kContinuous);

  t.controllers.Write(Net(3, 5));
  ASSERT_TRUE(StatusWhere(t.status, 3, [](auto& s) { return s.controller_version == 5; }, &s));
  EXPECT_EQ(s.refused_controllers, 3u);
}

TEST_F(RobotServiceTest, RefusesNonFiniteReadingsAndCountsThem) {
  Peer t(2);
  robot::RobotOptions o;
  o.ids = {1};
  const std::string history = (std::filesystem::temp_directory_path() /
                               ("shoal-refused-" + std::to_string(::getpid()) + ".jsonl")).string();
  std::filesystem::remove(history);
  o.event_log = history;
  Start(o, 2);
  t.Assign(1, 0);
  t.controllers.Write(Net(1, 1));
  msg::RobotStatus s;
  ASSERT_TRUE(StatusWhere(t.status, 1, [](auto& s) { return s.controller_version == 1 && s.has_assignment; }, &s));
  t.sensors.Write(Reading(1, 0));
  std::vector<msg::ActionCommand> got;
  ASSERT_TRUE(WaitUntil([&] { return t.actions.Take(got) > 0 || !got.empty(); }));
  const msg::ActionCommand first = got[0];
  t.sensors.Write(Reading(1, 1, std::nan(""), 0.3));
  t.sensors.Write(Reading(1, 2, 0.1, INFINITY));
  ASSERT_TRUE(WaitUntil([&] {
    t.actions.Take(got);
    return got.size() >= 3;
  }));
  for (size_t i = 1; i < 3; ++i) {  // the robot holds its last action, the network never sees the value
    EXPECT_EQ(got[i].tick, i);
    EXPECT_EQ(got[i].turn, first.turn);
    EXPECT_EQ(got[i].speed, first.speed);
  }
  ASSERT_TRUE(StatusWhere(t.status, 1, [](auto& s) { return s.refused_readings == 2; }, &s));
  EXPECT_EQ(s.memory_size, 1u);  // refused readings are not remembered
  // A good reading ends the run of refusals; the next bad one starts another:
  // two runs, two events in the history, not one per reading.
  t.sensors.Write(Reading(1, 3));
  t.sensors.Write(Reading(1, 4, std::nan(""), 0.3));
  ASSERT_TRUE(StatusWhere(t.status, 1, [](auto& s) { return s.refused_readings == 3; }, &s));
  int runs = 0;
  for (const auto& e : fleet::ReadHistory(history))
    if (e.event == "reading_refused") ++runs;
  EXPECT_EQ(runs, 2);
  std::filesystem::remove(history);
}

TEST_F(RobotServiceTest, OneProcessHostsSeveralRobots) {
  Peer t(3);
  robot::RobotOptions o;
  o.ids = {5, 6, 7};
  Start(o, 3);
  for (uint32_t id : o.ids) {
    t.Assign(id, static_cast<int32_t>(id) - 1);
    t.controllers.Write(Net(id, 1));
  }
  std::set<uint32_t> answered;
  uint64_t tick = 0;
  ASSERT_TRUE(WaitUntil([&] {
    ++tick;  // a robot answers a repeated tick with its cached answer
    for (uint32_t id : o.ids) t.sensors.Write(Reading(id, tick));
    t.actions.ForEach([&](const msg::ActionCommand& a) {
      if (a.controller_version == 1) answered.insert(a.robot_id);
    });
    return answered.size() == 3;
  }));
}

// A batched host answers its batch in one batch, names its host in its
// status, ignores another host's batch and still answers a single reading
// (the audio driver's) on the robot's own topic.
TEST_F(RobotServiceTest, ABatchedHostAnswersABatchInOneSampleAndASingleReadingAlone) {
  Peer t(4);
  auto batches = t.p->CreateWriter(topics::kSensorBatch);
  auto answers = t.p->CreateReader(topics::kActionBatch);
  robot::RobotOptions o;
  o.ids = {5, 6, 7};
  o.batch = true;
  Start(o, 4);
  for (uint32_t id : o.ids) {
    t.Assign(id, static_cast<int32_t>(id) - 1);
    t.controllers.Write(Net(id, 1));
  }
  msg::RobotStatus st;
  ASSERT_TRUE(StatusWhere(t.status, 6, [](const msg::RobotStatus& s) { return s.controller_version == 1; }, &st));
  EXPECT_EQ(st.batch_host, 5u);
  std::vector<msg::ActionBatch> got;
  uint64_t tick = 0;
  ASSERT_TRUE(WaitUntil([&] {
    ++tick;
    msg::SensorBatch other{6, tick, {Reading(6, tick)}};  // host 6 is not a host here: robot 6's is host 5
    batches.Write(other);
    msg::SensorBatch b{5, tick, {Reading(5, tick), Reading(6, tick), Reading(7, tick)}};
    batches.Write(b);
    answers.Take(got);
    return !got.empty();
  }));
  const msg::ActionBatch& a = got.front();
  EXPECT_EQ(a.host_id, 5u);
  ASSERT_EQ(a.actions.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(a.actions[i].robot_id, 5 + i);
    EXPECT_EQ(a.actions[i].tick, a.tick);
    EXPECT_EQ(a.actions[i].controller_version, 1u);
  }
  for (const msg::ActionBatch& b : got) EXPECT_EQ(b.actions.size(), 3u) << "host 6's batch was answered";
  std::vector<msg::ActionCommand> single;
  t.actions.Take(single);
  EXPECT_TRUE(single.empty()) << "a batch was answered on the per-robot topic";
  ASSERT_TRUE(WaitUntil([&] {
    ++tick;
    t.sensors.Write(Reading(6, tick));
    t.actions.Take(single);
    return !single.empty();
  }));
  EXPECT_EQ(single.front().robot_id, 6u);
}

// A batched host's periodic statuses stay spread over the period after all
// its robots changed at once: the world and the console take them as the
// host's heartbeat, and a thousand robots assigned in one go used to share
// one slot, leaving the host silent for the whole period (20 s at 1 000
// robots) and every robot taken for gone.
TEST_F(RobotServiceTest, ABatchedHostKeepsReportingEvenlyAfterAllItsRobotsChangeAtOnce) {
  Peer t(26);
  robot::RobotOptions o;
  for (uint32_t id = 1; id <= 100; ++id) o.ids.push_back(id);
  o.batch = true;
  o.status_rate_cap = 100;  // each robot reports once a second
  Start(o, 26);
  for (uint32_t id : o.ids) {
    t.Assign(id, static_cast<int32_t>(id) - 1);
    t.controllers.Write(Net(id, 1));
  }
  std::set<uint32_t> ready;
  ASSERT_TRUE(WaitUntil([&] {
    t.status.ForEach([&](const msg::RobotStatus& s) {
      if (s.has_assignment && s.controller_version == 1) ready.insert(s.robot_id);
    });
    return ready.size() == o.ids.size();
  }));
  const auto until = std::chrono::steady_clock::now() + 2500ms;
  auto last = std::chrono::steady_clock::now();
  auto widest = std::chrono::steady_clock::duration::zero();
  int heard = 0;
  while (std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(5ms);
    int n = 0;
    t.status.ForEach([&](const msg::RobotStatus&) { ++n; });
    if (n == 0) continue;
    const auto now = std::chrono::steady_clock::now();
    widest = std::max(widest, now - last);
    last = now;
    heard += n;
  }
  widest = std::max(widest, std::chrono::steady_clock::now() - last);
  EXPECT_GT(heard, 150) << "100 robots at one status a second each, for 2.5 s";
  EXPECT_LT(widest, 400ms) << "the host fell silent for "
                           << std::chrono::duration_cast<std::chrono::milliseconds>(widest).count() << " ms";
}

TEST_F(RobotServiceTest, ASecondProcessForTheSameIdRefusesToStart) {
  robot::RobotOptions o;
  o.ids = {4};
  int first = -1;
  Start(o, 4, &first);
  Peer t(4);
  msg::RobotStatus s;
  ASSERT_TRUE(StatusWhere(t.status, 4, [](auto&) { return true; }, &s));
  robot::RobotOptions twin = o;
  twin.claim_wait_s = 0.5;
  twin.quiet = true;
  auto p = Memory(4);
  EXPECT_EQ(robot::RobotService(twin, *p).Run({}), 2);
  // `first` lives in this scope: the thread that writes it is joined here.
  stop_.request_stop();
  for (auto& t : threads_) t.join();
  threads_.clear();
}

// What a hostile or broken writer may send: sizes that disagree with the
// sequences, a network too large to allocate. Each is refused with a reason,
// before anything the size claims is allocated.
TEST(WireTest, ControllersWhoseSizesDisagreeAreRefused) {
  const msg::Controller good = Net(1, 1);
  EXPECT_NO_THROW(service::FromWire(good));
  msg::Controller c = good;
  c.weights.pop_back();
  EXPECT_THROW(service::FromWire(c), std::invalid_argument);
  c = good;
  c.hidden = 1'000'000'000;
  try {
    service::FromWire(c);
    ADD_FAILURE() << "a network of 10^9 hidden nodes was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("hidden"), std::string::npos) << e.what();
  }
  c = good;
  c.transfer.push_back(7);
  EXPECT_THROW(service::FromWire(c), std::invalid_argument);
  c = good;
  c.output_kind = 9;
  EXPECT_THROW(service::FromWire(c), std::invalid_argument);
}

// With rejoin_s (set with DDS-Security), a robot that hears no world clock,
// or has no assignment and controller, before its first reading asks for a
// new participant; one that hears the world and has both goes on waiting.
TEST_F(RobotServiceTest, AsksForANewParticipantOnlyWhileNoWorldIsHeard) {
  robot::RobotOptions o;
  o.ids = {6};
  o.rejoin_s = 0.3;
  o.claim_wait_s = 0.1;
  o.status_period_s = 0.02;
  o.quiet = true;
  // The world's clock every 50 ms for `s` seconds on `peer`'s participant.
  const auto clocks = [](Peer& peer, double s) {
    auto clock = peer.p->CreateWriter(transport::topics::kWorldClock);
    for (int i = 0; i < static_cast<int>(s / 0.05); ++i) {
      msg::WorldClock c;
      c.state = msg::WorldState::kWaiting;
      clock.Write(c);
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  };
  {  // nobody at all
    auto alone = Memory(16);
    const auto t0 = std::chrono::steady_clock::now();
    EXPECT_EQ(robot::RobotService(o, *alone).Run({}), service::kExitRejoin);
    EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(3));
  }
  {  // assigned and given a controller, but no world
    Peer assigner(18);
    assigner.Assign(6, 0);
    assigner.controllers.Write(Net(6, 1));
    auto p = Memory(18);
    EXPECT_EQ(robot::RobotService(o, *p).Run({}), service::kExitRejoin);
  }
  {  // a world, but no assignment
    Peer world(21);
    std::atomic<int> rc{-1};
    std::thread robot([&] {
      auto p = Memory(21);
      rc = robot::RobotService(o, *p).Run({});
    });
    clocks(world, 1.0);
    EXPECT_EQ(rc.load(), service::kExitRejoin) << "a robot that heard the world but got no assignment waited on";
    robot.join();
  }
  // The world, an assignment and a controller: it waits, past many rejoin_s.
  std::atomic<int> rc{-1};
  std::stop_source stop;
  std::thread robot([&] {
    auto p = Memory(17);
    rc = robot::RobotService(o, *p).Run(stop.get_token());
  });
  Peer console(17);
  console.Assign(6, 0);
  console.controllers.Write(Net(6, 1));
  msg::RobotStatus st;
  ASSERT_TRUE(StatusWhere(console.status, 6, [](const msg::RobotStatus& s) { return s.has_assignment; }, &st))
      << "the robot never reported its assignment";
  clocks(console, 1.5);  // five times rejoin_s
  EXPECT_EQ(rc.load(), -1) << "the robot left although it heard the world and had its assignment";
  stop.request_stop();
  robot.join();
  EXPECT_EQ(rc.load(), 0);
}

// A claimed robot that joins again (a secure pair never matched) keeps the
// id it claimed and its instance: the next run on a new participant hosts
// that id without claiming again.
TEST_F(RobotServiceTest, AClaimedRobotJoinsAgainWithItsIdAndInstance) {
  robot::RobotOptions o;
  o.claim = fleet::ClaimRange{4, 4};
  o.held = std::make_shared<robot::RobotOptions::HeldClaim>();
  o.claim_wait_s = 0.1;
  o.rejoin_s = 0.3;
  o.status_period_s = 0.02;
  o.quiet = true;
  {  // nobody else: it claims 4, hears no world and asks to join again
    auto alone = Memory(23);
    EXPECT_EQ(robot::RobotService(o, *alone).Run({}), service::kExitRejoin);
  }
  ASSERT_EQ(o.held->id, 4u);
  const std::string instance = o.held->instance;
  ASSERT_FALSE(instance.empty());
  Peer t(24);
  std::atomic<int> rc{-1};
  std::thread robot([&] {
    auto p = Memory(24);
    rc = robot::RobotService(o, *p).Run({});
  });
  std::set<std::string> heard;
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_TRUE(WaitUntil(
      [&] {
        t.status.ForEach([&](const msg::RobotStatus& s) {
          if (s.robot_id == 4) heard.insert(s.instance);
        });
        return !heard.empty();
      },
      5s));
  // Its status came before a claim could have (a claim listens 3.5 s first).
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(3));
  robot.join();
  EXPECT_EQ(rc.load(), service::kExitRejoin);  // still no world: it asks again
  EXPECT_EQ(heard, (std::set<std::string>{instance}));
}

// Three processes given the range 1-2 and no id: two take 1 and 2, one
// each, and the third stands by; when robot 2's process stops, the spare
// takes id 2.
TEST_F(RobotServiceTest, ClaimantsTakeDistinctIdsAndASpareTakesOverAStoppedOne) {
  Peer t(5);
  robot::RobotOptions o;
  o.claim = fleet::ClaimRange{1, 2};
  o.quiet = true;
  std::stop_source first_two;
  std::vector<std::thread> claimants;
  for (int i = 0; i < 2; ++i)
    claimants.emplace_back([o, token = first_two.get_token()] {
      auto p = Memory(5);
      robot::RobotService(o, *p).Run(token);
    });
  std::map<uint32_t, std::set<std::string>> instances;
  auto heard = [&](size_t ids) {
    return WaitUntil(
        [&] {
          t.status.ForEach([&](const msg::RobotStatus& s) {
            if (s.message != "shut down") instances[s.robot_id].insert(s.instance);
          });
          return instances.size() >= ids;
        },
        20s);
  };
  ASSERT_TRUE(heard(2));
  EXPECT_EQ(instances.size(), 2u);
  EXPECT_EQ(instances.count(1), 1u);
  EXPECT_EQ(instances.count(2), 1u);
  EXPECT_EQ(instances[1].size(), 1u);
  EXPECT_EQ(instances[2].size(), 1u);
  Start(o, 5);  // the spare
  std::this_thread::sleep_for(6s);  // past its claim: it must not take 1 or 2 now
  t.status.ForEach([&](const msg::RobotStatus& s) { instances[s.robot_id].insert(s.instance); });
  EXPECT_EQ(instances.size(), 2u);
  EXPECT_EQ(instances[1].size(), 1u);
  EXPECT_EQ(instances[2].size(), 1u);
  first_two.request_stop();  // both stop; the spare takes one of their ids
  for (auto& th : claimants) th.join();
  const size_t before = instances[1].size() + instances[2].size();
  ASSERT_TRUE(WaitUntil(
      [&] {
        t.status.ForEach([&](const msg::RobotStatus& s) {
          if (s.message != "shut down") instances[s.robot_id].insert(s.instance);
        });
        return instances[1].size() + instances[2].size() > before;
      },
      20s));
}

// With rejoin_s (set with DDS-Security), a world that hears no one while it
// waits asks for a new participant, and so does one that hears the console
// (its assignments) but no robot, or the console's leader commands and a
// robot but no assignment; one that hears assignments and a robot waits on
// (until its start timeout).
TEST(WorldServiceTest, AsksForANewParticipantWhileItHearsNoConsoleOrNoRobot) {
  world::WorldOptions o;
  o.params.robots = 2;
  o.params.duration = 0.1;
  o.rejoin_s = 0.3;
  o.start_timeout_s = 1.5;
  o.quiet = true;
  auto alone = Memory(19);
  EXPECT_EQ(world::WorldService(o, *alone).Run({}), service::kExitRejoin);
  auto heard = Memory(20);
  auto t = Memory(20);
  auto formation = t->CreateWriter(topics::kFormation);
  msg::FormationAssignment a;
  a.robot_id = 1;
  formation.Write(a);
  EXPECT_EQ(world::WorldService(o, *heard).Run({}), service::kExitRejoin) << "the console heard, no robot";
  auto status = t->CreateWriter(topics::kRobotStatus);
  msg::RobotStatus st;
  st.robot_id = 1;
  st.controller = "none";  // not ready: no controller yet
  std::atomic<int> rc{-1};
  std::thread world([&] { rc = world::WorldService(o, *heard).Run({}); });
  while (rc.load() == -1) {  // statuses are volatile: sent while the world listens
    status.Write(st);
    std::this_thread::sleep_for(50ms);
  }
  world.join();
  EXPECT_EQ(rc.load(), 2) << "robot 1 never got ready: the start timeout, not a rejoin";
  // The console's leader commands and a robot heard, but no assignment: the
  // console's formation writer never matched, so it asks again too.
  auto half = Memory(25);
  auto u = Memory(25);
  auto leader = u->CreateWriter(topics::kLeaderCommand);
  auto status2 = u->CreateWriter(topics::kRobotStatus);
  std::atomic<int> rc2{-1};
  std::thread world2([&] { rc2 = world::WorldService(o, *half).Run({}); });
  while (rc2.load() == -1) {
    leader.Write(msg::LeaderCommand{});
    status2.Write(st);
    std::this_thread::sleep_for(50ms);
  }
  world2.join();
  EXPECT_EQ(rc2.load(), service::kExitRejoin) << "leader commands and a robot heard, no assignment";
}

// The console and the robots as a world test plays them: one participant
// with the endpoints the world talks to, on the world's domain.
struct WorldPeer {
  explicit WorldPeer(int domain)
      : p(Memory(domain)),
        formation(p->CreateWriter(topics::kFormation)),
        status(p->CreateWriter(topics::kRobotStatus)),
        actions(p->CreateWriter(topics::kAction)),
        batch_actions(p->CreateWriter(topics::kActionBatch)),
        leader(p->CreateWriter(topics::kLeaderCommand)),
        sensors(p->CreateReader(topics::kSensor)),
        batches(p->CreateReader(topics::kSensorBatch)),
        poses(p->CreateReader(topics::kPose)),
        clock(p->CreateReader(topics::kWorldClock)) {}

  // Each robot follows the one before it.
  void AssignLine(std::initializer_list<uint32_t> ids) {
    for (uint32_t id : ids) {
      msg::FormationAssignment a;
      a.robot_id = id;
      a.leader_id = static_cast<int32_t>(id) - 1;
      formation.Write(a);
    }
  }
  // A ready robot's status: assigned, with a controller.
  void Ready(uint32_t id, const std::string& instance, uint32_t batch_host = 0) {
    msg::RobotStatus s;
    s.robot_id = id;
    s.instance = instance;
    s.controller = "network";
    s.has_assignment = true;
    s.batch_host = batch_host;
    status.Write(s);
  }
  // The console's part: a leader command for each tick the leader's pose is shown.
  void Lead() {
    poses.ForEach([&](const msg::Pose& pose) {
      if (pose.robot_id == 0) leader.Write({0, pose.tick, 0.0, 1.0, false});
    });
  }
  bool Finished() {
    clock.ForEach([&](const msg::WorldClock& c) { finished = finished || c.state == msg::WorldState::kFinished; });
    return finished;
  }

  std::unique_ptr<transport::Participant> p;
  transport::Writer<msg::FormationAssignment> formation;
  transport::Writer<msg::RobotStatus> status;
  transport::Writer<msg::ActionCommand> actions;
  transport::Writer<msg::ActionBatch> batch_actions;
  transport::Writer<msg::LeaderCommand> leader;
  transport::Reader<msg::SensorReading> sensors;
  transport::Reader<msg::SensorBatch> batches;
  transport::Reader<msg::Pose> poses;
  transport::Reader<msg::WorldClock> clock;
  bool finished = false;
};

// The world on a participant of its own, in a thread; its exit code in *rc.
std::thread StartWorld(const world::WorldOptions& o, int domain, int* rc) {
  return std::thread([o, domain, rc] {
    auto p = Memory(domain);
    *rc = world::WorldService(o, *p).Run({});
  });
}

TEST(WorldServiceTest, IgnoresAndCountsActionsForUnknownRobotsAndNonFiniteOnes) {
  const std::string report = (std::filesystem::temp_directory_path() / ("world_test_" + std::to_string(getpid()) + ".json")).string();
  world::WorldOptions o;
  o.params.robots = 3;
  o.params.duration = 0.1;  // 5 ticks
  o.lockstep = true;
  o.report_path = report;
  o.quiet = true;
  int rc = -1;
  std::thread world = StartWorld(o, 5, &rc);
  WorldPeer t(5);
  t.AssignLine({1, 2});
  bool bad_sent = false;
  const auto end = std::chrono::steady_clock::now() + 10s;
  while (!t.Finished() && std::chrono::steady_clock::now() < end) {
    for (uint32_t id : {1u, 2u}) t.Ready(id, "test");
    t.Lead();
    t.sensors.ForEach([&](const msg::SensorReading& r) {
      if (!bad_sent) {
        t.actions.Write({99, r.tick, 0, msg::ActionKind::kContinuous, 0, 0.0, 1.0, 1, 0, 0});
        t.actions.Write({r.robot_id, r.tick, 0, msg::ActionKind::kContinuous, 0, std::nan(""), 1.0, 1});
        bad_sent = true;
      }
      t.actions.Write({r.robot_id, r.tick, 0, msg::ActionKind::kContinuous, 0, 0.0, 1.0, 1});
    });
    std::this_thread::sleep_for(1ms);
  }
  world.join();
  EXPECT_EQ(rc, 0);
  std::ifstream in(report);
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["ticks"], 5);
  EXPECT_EQ(j["refused_actions"], 2);
  EXPECT_EQ(j["missing_actions"], 0);
  std::filesystem::remove(report);
}

// The world serves a batched host (robots 2 and 3) and a robot of its own
// (1) in one run: one batch per tick for the host, single readings for the
// other, answers taken from both; the host's robots live on its heartbeat
// (robot 3's status is heard once, robot 2's all along).
TEST(WorldServiceTest, ServesABatchedHostAndASingleRobotInOneRun) {
  const std::string report = (std::filesystem::temp_directory_path() / ("world_batch_" + std::to_string(getpid()) + ".json")).string();
  world::WorldOptions o;
  o.params.robots = 4;
  o.params.duration = 0.2;  // 10 ticks
  o.lockstep = true;
  o.robot_timeout_s = 0.5;
  o.start_timeout_s = 5;
  o.report_path = report;
  o.quiet = true;
  int rc = -1;
  std::thread world = StartWorld(o, 6, &rc);
  WorldPeer t(6);
  t.AssignLine({1, 2, 3});
  EXPECT_TRUE(WaitUntil([&] { return t.status.matched() > 0; }));  // the world's reader is there
  t.Ready(3, "test", 2);
  std::this_thread::sleep_for(700ms);  // older than the timeout by the time the world could start
  std::set<uint32_t> single_robots;
  std::map<uint64_t, std::vector<uint32_t>> batched;  // tick -> robots in its batch
  const auto end = std::chrono::steady_clock::now() + 10s;
  while (!t.Finished() && std::chrono::steady_clock::now() < end) {
    t.Ready(1, "test");
    t.Ready(2, "test", 2);
    t.Lead();
    t.sensors.ForEach([&](const msg::SensorReading& r) {
      single_robots.insert(r.robot_id);
      // A robot on this machine stamps its answer: taken now, decided in a millisecond or more.
      const int64_t taken = service::MonotonicNs();
      std::this_thread::sleep_for(1ms);
      t.actions.Write({r.robot_id, r.tick, 0, msg::ActionKind::kContinuous, 0, 0.0, 1.0, 1, taken, service::MonotonicNs()});
    });
    t.batches.ForEach([&](const msg::SensorBatch& b) {
      msg::ActionBatch a{b.host_id, b.tick, {}};
      std::vector<uint32_t>& ids = batched[b.tick];
      ids.clear();
      for (const msg::SensorReading& r : b.readings) {
        ids.push_back(r.robot_id);
        a.actions.push_back({r.robot_id, r.tick, 0, msg::ActionKind::kContinuous, 0, 0.1, 1.0, 1, 0, 0});
      }
      EXPECT_EQ(b.host_id, 2u);
      t.batch_actions.Write(a);
    });
    std::this_thread::sleep_for(1ms);
  }
  world.join();
  EXPECT_EQ(rc, 0);
  EXPECT_EQ(single_robots, std::set<uint32_t>{1});
  EXPECT_EQ(batched.size(), 10u);
  for (const auto& [tick, ids] : batched) EXPECT_EQ(ids, (std::vector<uint32_t>{2, 3})) << "tick " << tick;
  std::ifstream in(report);
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["ticks"], 10);
  EXPECT_EQ(j["missing_actions"], 0);
  EXPECT_EQ(j["refused_actions"], 0);
  // Robot 1's answers split into hops; the batch's, stamped with no clock
  // (0), are counted as unknown rather than taken for hops.
  EXPECT_EQ(j["hops_us"]["samples"], 10);
  EXPECT_EQ(j["hops_us"]["unknown"], 20);
  EXPECT_GE(j["hops_us"]["in_robot"]["p50"].get<double>(), 1000.0);
  EXPECT_LT(j["hops_us"]["in_robot"]["p50"].get<double>(), 1e6);
  EXPECT_GE(j["hops_us"]["to_robot"]["p50"].get<double>(), 0.0);
  EXPECT_GE(j["hops_us"]["to_world"]["p50"].get<double>(), 0.0);
  std::filesystem::remove(report);
}

// A host restarted with fewer robots (a new instance) is not the heartbeat
// of the robot it dropped: that robot's last status came from the old
// process, so the world does not count it ready and does not start.
TEST(WorldServiceTest, ARobotItsHostNoLongerRunsIsNotKeptAliveByTheNewHost) {
  world::WorldOptions o;
  o.params.robots = 3;
  o.params.duration = 0.1;
  o.lockstep = true;
  o.robot_timeout_s = 0.5;
  o.start_timeout_s = 2;
  o.quiet = true;
  int rc = -1;
  std::thread world = StartWorld(o, 7, &rc);
  WorldPeer t(7);
  t.AssignLine({1, 2});
  EXPECT_TRUE(WaitUntil([&] { return t.status.matched() > 0; }));
  t.Ready(2, "host:1:old", 1);
  std::this_thread::sleep_for(700ms);  // robot 2's own status is stale before robot 1 is heard
  const auto end = std::chrono::steady_clock::now() + 4s;
  while (std::chrono::steady_clock::now() < end) {
    t.Ready(1, "host:2:new", 1);
    t.Lead();
    std::this_thread::sleep_for(5ms);
  }
  world.join();
  EXPECT_EQ(rc, 2) << "the world started with robot 2 kept alive by a process that no longer runs it";
}

}  // namespace
}  // namespace shoal
