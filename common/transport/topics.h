// Every topic's name and QoS, defined once (services/README.md). Readers and
// writers of a topic always use the same QoS, so a mismatch that DDS would
// silently refuse (a volatile writer and a transient-local reader never
// match) cannot happen.
#pragma once

#include "common/transport/wire.h"

namespace shoal::transport {

enum class Reliability { kBestEffort, kReliable };
enum class Durability { kVolatile, kTransientLocal };

struct Qos {
  Reliability reliability = Reliability::kBestEffort;
  Durability durability = Durability::kVolatile;
  int depth = 1;  // keep last, per key
  // A reader's own keep-last depth per key (0: `depth`). History is not a
  // matching policy: a reader may keep more than its writers do. Where several
  // writers send one key (two farm workers pushing to one robot), a reader
  // keeping one would let the second sample replace the first before it is
  // taken, and a push would be lost; the writers keep one, so a late joiner
  // still gets only each writer's newest (the in-memory bus of the unit
  // tests keeps one per key, whoever wrote it).
  int reader_depth = 0;
};

// The QoS a reader of `qos` is created with.
constexpr Qos ForReader(Qos qos) {
  if (qos.reader_depth > 0) qos.depth = qos.reader_depth;
  return qos;
}

template <class T>
struct Topic {
  using Type = T;
  const char* name;
  Qos qos;
};

namespace topics {
using R = Reliability;
using D = Durability;

// Sensor and action: the 50 Hz loop. Losing one is cheaper than waiting for
// it; the world and the robot both recover (see services/world).
inline constexpr Topic<msg::SensorReading> kSensor{"shoal/sensor", {R::kBestEffort, D::kVolatile, 2}};
inline constexpr Topic<msg::ActionCommand> kAction{"shoal/action", {R::kBestEffort, D::kVolatile, 4}};
// A host process's robots' readings and actions, one sample per tick each
// way (idl/shoal.idl); the world serves these and the per-robot topics both.
inline constexpr Topic<msg::SensorBatch> kSensorBatch{"shoal/sensor_batch", {R::kBestEffort, D::kVolatile, 2}};
inline constexpr Topic<msg::ActionBatch> kActionBatch{"shoal/action_batch", {R::kBestEffort, D::kVolatile, 4}};
inline constexpr Topic<msg::Pose> kPose{"shoal/pose", {R::kBestEffort, D::kVolatile, 2}};
inline constexpr Topic<msg::LeaderCommand> kLeaderCommand{"shoal/leader_command", {R::kReliable, D::kVolatile, 4}};
inline constexpr Topic<msg::WorldClock> kWorldClock{"shoal/world_clock", {R::kBestEffort, D::kVolatile, 1}};
// Late joiners (a restarted robot) get the latest sample per robot.
inline constexpr Topic<msg::FormationAssignment> kFormation{"shoal/formation",
                                                            {R::kReliable, D::kTransientLocal, 1}};
inline constexpr Topic<msg::Controller> kController{"shoal/controller", {R::kReliable, D::kTransientLocal, 1, 8}};
inline constexpr Topic<msg::RobotStatus> kRobotStatus{"shoal/robot_status", {R::kReliable, D::kVolatile, 2}};
// The learning farm's topics are volatile on purpose: a robot re-sends its
// memory and request until a worker acknowledges it (a farm that is down
// loses nothing), and a worker's durable state is its spool, not a writer's
// history. Controllers are transient local (above): a restarted robot gets
// the newest version from every writer that pushed it one.
inline constexpr Topic<msg::RecentMemory> kMemory{"shoal/memory", {R::kReliable, D::kVolatile, 4}};
inline constexpr Topic<msg::LearnRequest> kLearnRequest{"shoal/learn_request", {R::kReliable, D::kVolatile, 8}};
inline constexpr Topic<msg::LearnStatus> kLearnStatus{"shoal/learn_status", {R::kReliable, D::kVolatile, 8}};
inline constexpr Topic<msg::FarmWorker> kFarmWorker{"shoal/farm_worker", {R::kBestEffort, D::kVolatile, 1}};
// Claims stay readable for a late claimant while their writer lives.
inline constexpr Topic<msg::RobotClaim> kRobotClaim{"shoal/robot_claim", {R::kReliable, D::kTransientLocal, 1}};
}  // namespace topics

}  // namespace shoal::transport
