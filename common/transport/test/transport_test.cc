// Each backend against the semantics the services rely on. The DDS backends
// run two participants in this process, which talk over the real middleware.
#include "common/base/test/wait_until.h"
#include "common/transport/transport.h"

#include <gtest/gtest.h>
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <chrono>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>

namespace shoal::transport {
namespace {

using namespace std::chrono_literals;

// Concurrent tests must not hear each other: a domain no other running test
// holds, by the lock files the integration tests take (tests/integration/
// lib.sh), held until this process exits. A domain from the PID alone let
// two tests meet when their PIDs differed by a multiple of the range.
int TestDomain() {
  static const int domain = [] {
    for (int k = 0; k < 120; ++k) {
      const int d = 100 + static_cast<int>((getpid() + k) % 120);
      const std::string path = "/tmp/shoal-it-domain-" + std::to_string(d) + ".lock";
      const int fd = open(path.c_str(), O_CREAT | O_WRONLY | O_CLOEXEC, 0666);
      if (fd < 0) continue;
      if (flock(fd, LOCK_EX | LOCK_NB) == 0) return d;  // fd stays open: the lock is held until exit
      close(fd);
    }
    throw std::runtime_error("every DDS domain 100-219 is held by another test");
  }();
  return domain;
}

using testing::WaitUntil;

msg::Controller SampleController(uint32_t robot, uint64_t version) {
  msg::Controller c;
  c.robot_id = robot;
  c.version = version;
  c.inputs = 2;
  c.hidden = 3;
  c.outputs = 2;
  c.history = 1;
  c.output_kind = 1;
  c.input_min = 0;
  c.input_max = 4;
  c.output_min = -1;
  c.output_max = 1;
  for (int i = 0; i < 12; ++i) c.weights.push_back(0.1 * i - 0.55);
  c.transfer = {0, 1, 2};
  c.learner = "sim-ga-follow";
  c.parameters = "population 30";
  c.seed = 42;
  c.fitness = 0.5;
  c.fitness_kind = "mean distance m";
  return c;
}

class TransportTest : public ::testing::TestWithParam<std::pair<Backend, Backend>> {
 protected:
  static ParticipantOptions Options(Backend backend, const char* name) {
    ParticipantOptions o;
    o.backend = backend;
    o.domain = TestDomain();
    o.name = name;
    return o;
  }
  void SetUp() override {
    auto [a, b] = GetParam();
    if (!BackendAvailable(a) || !BackendAvailable(b)) GTEST_SKIP() << "backend not built";
    pub_ = Participant::Create(Options(a, "pub"));
    sub_ = Participant::Create(Options(b, "sub"));
  }
  std::unique_ptr<Participant> pub_, sub_;
};

TEST_P(TransportTest, EveryFieldArrives) {
  auto signal = std::make_shared<Signal>();
  auto reader = sub_->CreateReader(topics::kController, signal);
  auto writer = pub_->CreateWriter(topics::kController);
  ASSERT_TRUE(WaitUntil([&] { return writer.matched() > 0 && reader.matched() > 0; }));
  const msg::Controller sent = SampleController(7, 3);
  ASSERT_TRUE(writer.Write(sent));
  std::vector<msg::Controller> got;
  ASSERT_TRUE(WaitUntil([&] { return reader.Take(got) > 0 || !got.empty(); }));
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0], sent);
}

TEST_P(TransportTest, NestedSequencesArrive) {
  auto reader = sub_->CreateReader(topics::kMemory);
  auto writer = pub_->CreateWriter(topics::kMemory);
  ASSERT_TRUE(WaitUntil([&] { return writer.matched() > 0 && reader.matched() > 0; }));
  msg::RecentMemory m;
  m.robot_id = 3;
  m.memory_id = 9;
  m.controller_version = 2;
  for (int i = 0; i < 1000; ++i)
    m.pairs.push_back({0.1 * i, 0.5, 1.0 - 0.001 * i, static_cast<int8_t>(i % 3 - 1), 0.01, 1.2, uint64_t(i)});
  ASSERT_TRUE(writer.Write(m));
  std::vector<msg::RecentMemory> got;
  ASSERT_TRUE(WaitUntil([&] { return reader.Take(got) > 0 || !got.empty(); }));
  EXPECT_EQ(got.at(0), m);
}

// Many more robots than Fast DDS's default instance limit (10).
TEST_P(TransportTest, LateReaderGetsTheLatestSamplePerKey) {
  constexpr uint32_t kRobots = 40;
  auto writer = pub_->CreateWriter(topics::kController);
  for (uint64_t v = 1; v <= 3; ++v)
    for (uint32_t r = 1; r <= kRobots; ++r) ASSERT_TRUE(writer.Write(SampleController(r, 10 * r + v)));
  auto reader = sub_->CreateReader(topics::kController);
  std::vector<msg::Controller> got;
  ASSERT_TRUE(WaitUntil([&] {
    reader.Take(got);
    return got.size() >= kRobots;
  }));
  std::this_thread::sleep_for(100ms);
  reader.Take(got);
  ASSERT_EQ(got.size(), kRobots);
  std::map<uint32_t, uint64_t> version;
  for (auto& c : got) version[c.robot_id] = c.version;
  ASSERT_EQ(version.size(), kRobots);
  for (uint32_t r = 1; r <= kRobots; ++r) EXPECT_EQ(version[r], 10 * r + 3) << r;
}

// Two farm workers push to one robot a moment apart: a robot that takes its
// samples a little later must still see both (its reader keeps more than one
// per robot), or the newer push can be the one replaced and lost.
TEST_P(TransportTest, TwoWritersOfOneRobotBothReachAReaderThatTakesLate) {
  auto reader = sub_->CreateReader(topics::kController);
  auto first = pub_->CreateWriter(topics::kController);
  auto second = pub_->CreateWriter(topics::kController);
  ASSERT_TRUE(WaitUntil([&] { return first.matched() > 0 && second.matched() > 0 && reader.matched() >= 2; }));
  ASSERT_TRUE(first.Write(SampleController(5, 15)));
  ASSERT_TRUE(second.Write(SampleController(5, 13)));
  std::vector<msg::Controller> got;
  ASSERT_TRUE(WaitUntil([&] {
    std::this_thread::sleep_for(200ms);  // both have arrived before the first take
    reader.Take(got);
    return got.size() >= 2;
  }));
  std::set<uint64_t> versions;
  for (const auto& c : got) versions.insert(c.version);
  EXPECT_EQ(versions, (std::set<uint64_t>{13, 15}));
}

TEST_P(TransportTest, AFilteredReaderGetsOnlyItsRobots) {
  const RobotFilter mine = RobotFilter::Of({3, 4, 5, 9});
  EXPECT_EQ(mine.Text(), "3-5,9");
  EXPECT_EQ(RobotFilter::Parse("3-5,9").ranges, mine.ranges);
  EXPECT_THROW(RobotFilter::Parse("5-3"), std::invalid_argument);
  EXPECT_THROW(RobotFilter::Parse("1,x"), std::invalid_argument);
  auto reader = sub_->CreateReader(topics::kSensor, nullptr, &mine);
  auto all = sub_->CreateReader(topics::kSensor);
  auto writer = pub_->CreateWriter(topics::kSensor);
  ASSERT_TRUE(WaitUntil([&] { return writer.matched() >= 2 && reader.matched() > 0 && all.matched() > 0; }));
  std::vector<msg::SensorReading> got, every;
  ASSERT_TRUE(WaitUntil([&] {
    for (uint32_t r = 0; r < 12; ++r) {
      msg::SensorReading s;
      s.robot_id = r;
      writer.Write(s);
    }
    std::this_thread::sleep_for(20ms);
    reader.Take(got);
    all.Take(every);
    std::set<uint32_t> ids;
    for (auto& s : got) ids.insert(s.robot_id);
    return ids.size() == 4 && every.size() >= 12;
  }));
  for (auto& s : got) EXPECT_TRUE(mine.Accepts(s.robot_id)) << s.robot_id;
}

// A host of 1 000 robots gets its readings as one batch: larger than a UDP
// datagram (with a tree's neighbours, ~90 kB), so the vendors fragment it,
// best effort as it is; a reader filtered to its host gets no other host's.
TEST_P(TransportTest, AHostGetsItsOwnBatchOfAThousandReadingsWhole) {
  const RobotFilter host = RobotFilter::Of({1});
  auto reader = sub_->CreateReader(topics::kSensorBatch, nullptr, &host);
  auto writer = pub_->CreateWriter(topics::kSensorBatch);
  ASSERT_TRUE(WaitUntil([&] { return writer.matched() > 0 && reader.matched() > 0; }));
  const auto batch = [](uint32_t host_id, uint64_t tick) {
    msg::SensorBatch b{host_id, tick, {}};
    for (uint32_t i = 0; i < 1000; ++i) {
      msg::SensorReading r;
      r.robot_id = host_id + i;
      r.tick = tick;
      r.left = 0.001 * i;
      r.right = 1.0 / (i + 1);
      r.neighbours = {{host_id + i + 1, 0.5, 0.25}, {host_id + i + 2, 0.125, 1e-9}};
      b.readings.push_back(r);
    }
    return b;
  };
  std::vector<msg::SensorBatch> got;
  uint64_t tick = 0;
  ASSERT_TRUE(WaitUntil([&] {
    ++tick;
    writer.Write(batch(1001, tick));
    writer.Write(batch(1, tick));
    std::this_thread::sleep_for(20ms);
    reader.Take(got);
    return !got.empty();
  }));
  for (const msg::SensorBatch& b : got) {
    EXPECT_EQ(b.host_id, 1u);
    EXPECT_EQ(b, batch(1, b.tick)) << "tick " << b.tick;
  }
}

TEST_P(TransportTest, SignalWakesAWaiter) {
  auto signal = std::make_shared<Signal>();
  auto reader = sub_->CreateReader(topics::kRobotStatus, signal);
  auto writer = pub_->CreateWriter(topics::kRobotStatus);
  ASSERT_TRUE(WaitUntil([&] { return writer.matched() > 0 && reader.matched() > 0; }));
  std::thread t([&] {
    std::this_thread::sleep_for(20ms);
    msg::RobotStatus s;
    s.robot_id = 4;
    s.instance = "host:1:2";
    writer.Write(s);
  });
  bool woke = false;
  for (int i = 0; i < 50 && !woke; ++i) woke = signal->WaitFor(100ms) && reader.matched() > 0;
  t.join();
  EXPECT_TRUE(woke);
  std::vector<msg::RobotStatus> got;
  ASSERT_TRUE(WaitUntil([&] { return reader.Take(got) > 0 || !got.empty(); }));
  EXPECT_EQ(got.at(0).instance, "host:1:2");
}

std::string PairName(const ::testing::TestParamInfo<std::pair<Backend, Backend>>& info) {
  return std::string(BackendName(info.param.first)) + "_to_" + BackendName(info.param.second);
}

INSTANTIATE_TEST_SUITE_P(Backends, TransportTest,
                         ::testing::Values(std::pair{Backend::kInMemory, Backend::kInMemory},
                                           std::pair{Backend::kFastDds, Backend::kFastDds},
                                           std::pair{Backend::kCycloneDds, Backend::kCycloneDds},
                                           std::pair{Backend::kFastDds, Backend::kCycloneDds},
                                           std::pair{Backend::kCycloneDds, Backend::kFastDds}),
                         PairName);

TEST(Backend, NamesRoundTripAndBadNamesAreRefused) {
  for (Backend b : {Backend::kFastDds, Backend::kCycloneDds, Backend::kInMemory})
    EXPECT_EQ(ParseBackend(BackendName(b)), b);
  try {
    ParseBackend("opendds");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "dds = 'opendds': expected fastdds, cyclonedds or memory");
  }
}

TEST(DiscoveryServer, HostAndPortAreParsedAndBadOnesNamed) {
  DiscoveryServer ds = ParseDiscoveryServer("ds");
  EXPECT_EQ(ds.host, "ds");
  EXPECT_EQ(ds.port, 11811);
  ds = ParseDiscoveryServer("10.0.0.7:5000");
  EXPECT_EQ(ds.host, "10.0.0.7");
  EXPECT_EQ(ds.port, 5000);
  for (const char* bad : {":11811", "ds:", "ds:0", "ds:70000", "ds:12x"}) {
    try {
      ParseDiscoveryServer(bad);
      FAIL() << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("'") + bad + "'"), std::string::npos) << e.what();
    }
  }
}

TEST(DiscoveryServer, AnUnknownNameFailsTheParticipantNamingIt) {
  if (!BackendAvailable(Backend::kFastDds)) GTEST_SKIP() << "no Fast DDS in this build";
  ParticipantOptions o;
  o.backend = Backend::kFastDds;
  o.domain = 0;
  o.discovery_server = ParseDiscoveryServer("no-such-host.invalid");
  o.discovery_resolve_wait_ms = 0;
  try {
    Participant::Create(o);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("'no-such-host.invalid': cannot resolve it"), std::string::npos) << e.what();
  }
}

TEST(DiscoveryServer, IsRefusedForOtherBackends) {
  ParticipantOptions o;
  o.backend = Backend::kInMemory;
  o.discovery_server = ParseDiscoveryServer("ds");
  EXPECT_THROW(Participant::Create(o), std::invalid_argument);
}

}  // namespace
}  // namespace shoal::transport
