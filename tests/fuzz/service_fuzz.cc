// What a robot process accepts from the wire, fed to a real robot service
// (two robots in one process, on the in-memory transport): sensor readings,
// formation assignments, controllers, the world's clock and the farm's learn
// status, in the order and with the contents the bytes give. Each sample is
// filled field by field (tests/fuzz/fill.h), so sequence lengths, ids, ticks
// and enums disagree freely; a controller is either such a sample or a valid
// network with a fuzzed header (version, effective tick, robot). The robot
// must refuse what it cannot use and keep running: no crash, no hang, no
// allocation that a sample merely asks for.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "common/base/rng.h"
#include "common/nn/network.h"
#include "common/transport/transport.h"
#include "services/common/service.h"
#include "services/robot/robot_service.h"
#include "tests/fuzz/fill.h"

using namespace shoal;
namespace topics = transport::topics;

namespace {

constexpr int kDomain = 7;

std::unique_ptr<transport::Participant> Bus() {
  return transport::Participant::Create({transport::Backend::kInMemory, kDomain, "fuzz"});
}

msg::Controller ValidController(fuzz::Bytes& in) {
  Rng rng(in.Byte());
  nn::NetworkShape shape;
  shape.hidden = 1 + in.Byte() % 8;
  msg::Controller c = service::ToWire(nn::Network::Random(shape, rng), {"fuzz", "", 0, 0, "", 0, ""}, 1, 1);
  c.robot_id = in.Byte() % 4;
  c.version = in.Scalar<uint64_t>();
  c.effective_tick = in.Byte() % 2 ? in.Scalar<uint64_t>() : 0;
  return c;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::Bytes in(data, size);
  auto peer = Bus();
  auto formation = peer->CreateWriter(topics::kFormation);
  auto controllers = peer->CreateWriter(topics::kController);
  auto sensors = peer->CreateWriter(topics::kSensor);
  auto clock = peer->CreateWriter(topics::kWorldClock);
  auto learn = peer->CreateWriter(topics::kLearnStatus);
  auto actions = peer->CreateReader(topics::kAction);

  robot::RobotOptions o;
  o.ids = {1, 2};
  o.claim_wait_s = 0;
  o.quiet = true;
  o.world_timeout_s = 60;
  std::stop_source stop;
  std::thread robot([&] {
    auto p = Bus();
    robot::RobotService(o, *p).Run(stop.get_token());
  });
  // Readings are answered as they arrive: wait for the robot's reader.
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (sensors.matched() == 0 && std::chrono::steady_clock::now() < give_up)
    std::this_thread::sleep_for(std::chrono::microseconds(200));

  for (int op = 0; op < 64 && !in.empty(); ++op) {
    switch (in.Byte() % 6) {
      case 0: {
        msg::FormationAssignment a;
        msg::Fill(in, a);
        a.robot_id %= 4;  // mostly the robots hosted here
        formation.Write(a);
        break;
      }
      case 1: {
        msg::Controller c;
        msg::Fill(in, c);
        c.robot_id %= 4;
        controllers.Write(c);
        break;
      }
      case 2:
        controllers.Write(ValidController(in));
        break;
      case 3: {
        msg::SensorReading s;
        msg::Fill(in, s);
        s.robot_id %= 4;
        sensors.Write(s);
        break;
      }
      case 4: {
        msg::WorldClock c;
        msg::Fill(in, c);
        clock.Write(c);
        break;
      }
      default: {
        msg::LearnStatus st;
        msg::Fill(in, st);
        st.robot_id %= 4;
        learn.Write(st);
        break;
      }
    }
    // Controllers, assignments and the clock are taken on the robot's main
    // loop: give it a moment, now and then, to take them before the readings.
    if (op % 8 == 7) std::this_thread::sleep_for(std::chrono::microseconds(300));
  }
  size_t acted = 0;
  actions.ForEach([&](const msg::ActionCommand& a) { acted += a.kind == msg::ActionKind::kContinuous; });
  if (std::getenv("SHOAL_FUZZ_VERBOSE") != nullptr) std::fprintf(stderr, "%zu actions from a controller\n", acted);
  stop.request_stop();
  robot.join();
  return 0;
}
