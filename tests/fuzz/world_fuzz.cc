// What the world process accepts from the wire, fed to a real world service
// (a 3-robot lockstep line on the in-memory transport): the robots' actions
// and statuses, the console's formation assignments and leader commands.
// The harness first gets the world running (valid assignments, ready
// statuses, the leader's command), then plays the bytes. Each op is one of
// the four samples filled field by field (tests/fuzz/fill.h; ids mostly in
// range, ticks mostly near the world's own, so that they are not all
// refused for being from elsewhere), or the valid answers to the tick the
// world waits on, so that it also runs ticks with hostile samples between
// them. The world must refuse what it cannot use and go on: no crash, no
// hang, nothing non-finite in the poses it publishes.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "common/transport/transport.h"
#include "services/world/world_service.h"
#include "tests/fuzz/fill.h"

using namespace shoal;
namespace topics = transport::topics;

namespace {

constexpr int kDomain = 8;

std::unique_ptr<transport::Participant> Bus() {
  return transport::Participant::Create({transport::Backend::kInMemory, kDomain, "fuzz"});
}

// A tick near `now`: the one before, the same or the next; or any.
uint64_t Near(fuzz::Bytes& in, uint64_t any, uint64_t now) {
  const uint8_t b = in.Byte();
  return b % 4 == 3 ? any : now + (b % 4) - std::min<uint64_t>(now, 1);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::Bytes in(data, size);
  auto peer = Bus();
  auto formation = peer->CreateWriter(topics::kFormation);
  auto status = peer->CreateWriter(topics::kRobotStatus);
  auto actions = peer->CreateWriter(topics::kAction);
  auto leader = peer->CreateWriter(topics::kLeaderCommand);
  auto sensors = peer->CreateReader(topics::kSensor);
  auto poses = peer->CreateReader(topics::kPose);

  world::WorldOptions o;
  o.params.robots = 3;
  o.params.duration = 0.2;  // 10 ticks
  o.lockstep = true;
  o.robot_timeout_s = 0.5;
  o.resend_s = 0.05;
  o.start_timeout_s = 3;
  o.quiet = true;
  std::stop_source stop;
  std::atomic<bool> done{false};
  std::thread world([&] {
    auto p = Bus();
    world::WorldService(o, *p).Run(stop.get_token());
    done = true;
  });
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  while ((formation.matched() == 0 || actions.matched() == 0) && std::chrono::steady_clock::now() < give_up)
    std::this_thread::sleep_for(std::chrono::microseconds(200));

  uint64_t tick = 0;
  bool running = false;
  auto check_poses = [&] {
    poses.ForEach([&](const msg::Pose& p) {
      if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.heading) && std::isfinite(p.speed)) return;
      std::fprintf(stderr, "the world published a non-finite pose of robot %u at tick %llu\n", p.robot_id,
                   static_cast<unsigned long long>(p.tick));
      std::abort();
    });
  };
  auto take_ticks = [&] {
    sensors.ForEach([&](const msg::SensorReading& r) {
      running = true;
      tick = std::max(tick, r.tick);
    });
    check_poses();
  };
  auto answer = [&](uint64_t k) {
    for (uint32_t id = 1; id <= 2; ++id) {
      msg::ActionCommand a;
      a.robot_id = id;
      a.tick = k;
      a.kind = msg::ActionKind::kContinuous;
      a.speed = 0.1;
      actions.Write(a);
    }
    msg::LeaderCommand c;
    c.tick = k;
    c.speed = 0.2;
    leader.Write(c);
  };
  // The valid start: robot 1 follows the leader, robot 2 follows robot 1.
  for (uint32_t id = 1; id <= 2; ++id) {
    msg::FormationAssignment a;
    a.robot_id = id;
    a.leader_id = static_cast<int32_t>(id - 1);
    formation.Write(a);
  }
  while (!running && !done && std::chrono::steady_clock::now() < give_up) {
    for (uint32_t id = 1; id <= 2; ++id) {
      msg::RobotStatus s;
      s.robot_id = id;
      s.has_assignment = true;
      s.controller = "network";
      status.Write(s);
    }
    answer(0);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    take_ticks();
  }

  for (int op = 0; op < 64 && !in.empty() && !done; ++op) {
    take_ticks();
    switch (in.Byte() % 6) {
      case 0: {
        msg::ActionCommand a;
        msg::Fill(in, a);
        a.robot_id %= 5;
        a.tick = Near(in, a.tick, tick);
        actions.Write(a);
        break;
      }
      case 1: {
        msg::FormationAssignment a;
        msg::Fill(in, a);
        a.robot_id %= 5;
        if (in.Byte() % 2) a.leader_id %= 5;
        formation.Write(a);
        break;
      }
      case 2: {
        msg::LeaderCommand c;
        msg::Fill(in, c);
        c.robot_id %= 2;
        c.tick = Near(in, c.tick, tick);
        leader.Write(c);
        break;
      }
      case 3: {
        msg::RobotStatus s;
        msg::Fill(in, s);
        s.robot_id %= 5;
        status.Write(s);
        break;
      }
      default:
        answer(tick);
        std::this_thread::sleep_for(std::chrono::microseconds(300));
        break;
    }
  }
  stop.request_stop();
  world.join();
  check_poses();
  if (std::getenv("SHOAL_FUZZ_VERBOSE") != nullptr)
    std::fprintf(stderr, "running %d, last tick %llu\n", running ? 1 : 0, static_cast<unsigned long long>(tick));
  return 0;
}
