// The C++ mapping of idl/shoal.idl that services and tools program against.
// Vendor-generated types (fastddsgen classes, idlc C structs) stay inside the
// transport backends; this header includes no DDS header, so a service that
// uses it compiles the same whichever vendor carries the samples.
//
// Every struct is described once by a field list (the SHOAL_WIRE_* macros):
// the struct itself and each backend's conversions are expanded from it, and
// wire_test checks the lists against the IDL, member by member, so the three
// cannot drift apart.
//
// Field-list entries:
//   V(type, name)        a scalar or an enum
//   S(name)              a string
//   Q(elem, name)        a sequence of scalars (std::vector<elem>)
//   N(elem, name)        a sequence of structs that have their own field list
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace shoal::msg {

enum class SensorSource : uint32_t { kSim, kHardware };
enum class ActionKind : uint32_t { kContinuous, kDiscrete, kStop };
enum class ClockMode : uint32_t { kRealTime, kLockstep };
enum class WorldState : uint32_t { kWaiting, kRunning, kFinished };
enum class FormationKind : uint32_t { kLine, kTree };
enum class ObserverState : uint32_t { kIdle, kWatching, kExploring, kWaiting, kRecording, kAsking, kLearningOnboard, kProbation };
enum class LearnState : uint32_t { kQueued, kRunning, kDone, kFailed };
enum class GraphState : uint32_t { kNone, kLocated, kUnknown, kSurprised };
inline const char* GraphStateName(GraphState s) {
  switch (s) {
    case GraphState::kNone: return "none";
    case GraphState::kLocated: return "located";
    case GraphState::kUnknown: return "unknown";
    case GraphState::kSurprised: return "surprised";
  }
  return "?";
}
// For people: "watching", "learning onboard", ...
inline const char* ObserverStateName(ObserverState s) {
  switch (s) {
    case ObserverState::kIdle: return "idle";
    case ObserverState::kWatching: return "watching";
    case ObserverState::kExploring: return "exploring";
    case ObserverState::kWaiting: return "waiting";
    case ObserverState::kRecording: return "recording";
    case ObserverState::kAsking: return "asking";
    case ObserverState::kLearningOnboard: return "learning onboard";
    case ObserverState::kProbation: return "probation";
  }
  return "?";
}

#define SHOAL_WIRE_BandReading(V, S, Q, N) \
  V(uint32_t, source_id)                   \
  V(double, left)                          \
  V(double, right)

#define SHOAL_WIRE_SensorReading(V, S, Q, N) \
  V(uint32_t, robot_id)                      \
  V(uint64_t, tick)                          \
  V(int64_t, stamp_ns)                       \
  V(double, left)                            \
  V(double, right)                           \
  V(double, intensity)                       \
  V(SensorSource, source)                    \
  N(BandReading, neighbours)

#define SHOAL_WIRE_ActionCommand(V, S, Q, N) \
  V(uint32_t, robot_id)                      \
  V(uint64_t, tick)                          \
  V(int64_t, sensor_stamp_ns)                \
  V(ActionKind, kind)                        \
  V(int8_t, discrete)                        \
  V(double, turn)                            \
  V(double, speed)                           \
  V(uint64_t, controller_version)            \
  V(int64_t, received_ns)                    \
  V(int64_t, answered_ns)

#define SHOAL_WIRE_Pose(V, S, Q, N) \
  V(uint32_t, robot_id)             \
  V(uint64_t, tick)                 \
  V(double, x)                      \
  V(double, y)                      \
  V(double, heading)                \
  V(double, speed)

#define SHOAL_WIRE_LeaderCommand(V, S, Q, N) \
  V(uint32_t, robot_id)                      \
  V(uint64_t, tick)                          \
  V(double, turn)                            \
  V(double, speed)                           \
  V(bool, finished)

#define SHOAL_WIRE_WorldClock(V, S, Q, N) \
  V(uint32_t, world_id)                   \
  V(uint64_t, tick)                       \
  V(double, sim_time)                     \
  V(ClockMode, mode)                      \
  V(WorldState, state)                    \
  V(uint32_t, robots)                     \
  V(uint64_t, late_actions)               \
  V(uint64_t, missing_actions)            \
  V(uint64_t, refused_actions)

#define SHOAL_WIRE_FormationAssignment(V, S, Q, N) \
  V(uint32_t, robot_id)                            \
  V(int32_t, leader_id)                            \
  V(FormationKind, kind)                           \
  Q(uint32_t, repel_ids)                           \
  V(double, band_low_hz)                           \
  V(double, band_high_hz)                          \
  V(double, repel_level)                           \
  V(double, repel_gain)                            \
  V(double, repel_bearing_gain)                    \
  V(double, repel_yield_level)                     \
  V(double, repel_yield_tie)                       \
  V(uint64_t, version)

#define SHOAL_WIRE_Controller(V, S, Q, N) \
  V(uint32_t, robot_id)                   \
  V(uint64_t, version)                    \
  V(uint64_t, request_id)                 \
  V(uint64_t, effective_tick)             \
  V(uint32_t, inputs)                     \
  V(uint32_t, hidden)                     \
  V(uint32_t, outputs)                    \
  V(uint32_t, history)                    \
  V(uint8_t, output_kind)                 \
  V(uint8_t, input_transform)             \
  V(double, input_min)                    \
  V(double, input_max)                    \
  V(double, output_min)                   \
  V(double, output_max)                   \
  Q(double, weights)                      \
  Q(uint8_t, transfer)                    \
  S(learner)                              \
  S(parameters)                           \
  V(uint64_t, seed)                       \
  V(double, fitness)                      \
  S(fitness_kind)

#define SHOAL_WIRE_RobotStatus(V, S, Q, N) \
  V(uint32_t, robot_id)                    \
  S(instance)                              \
  V(uint64_t, tick)                        \
  S(controller)                            \
  V(uint64_t, controller_version)          \
  V(bool, has_assignment)                  \
  V(int32_t, leader_id)                    \
  V(double, goal_metric)                   \
  V(ObserverState, observer)               \
  V(uint64_t, refused_controllers)         \
  V(uint64_t, refused_readings)            \
  V(uint32_t, memory_size)                 \
  S(message)                               \
  V(uint64_t, learn_request_id)            \
  V(uint64_t, previous_version)            \
  V(uint32_t, noticed)                     \
  V(uint32_t, kept)                        \
  V(uint32_t, rolled_back)                 \
  V(uint32_t, learned_onboard)             \
  V(double, goal_trend)                    \
  V(uint64_t, judged_version)              \
  V(bool, judged_kept)                     \
  V(double, judged_level)                  \
  V(double, judged_baseline)               \
  V(uint64_t, judged_tick)                 \
  V(GraphState, graph_state)               \
  V(int32_t, graph_cluster)                \
  V(double, graph_confidence)              \
  V(double, graph_surprise)                \
  V(int32_t, graph_progress)               \
  V(uint32_t, graph_clusters)              \
  V(uint32_t, surprised)                   \
  V(uint32_t, batch_host)

#define SHOAL_WIRE_SensorActionPair(V, S, Q, N) \
  V(double, left)                               \
  V(double, intensity)                          \
  V(double, right)                              \
  V(int8_t, action)                             \
  V(double, turn)                               \
  V(double, speed)                              \
  V(uint64_t, tick)

#define SHOAL_WIRE_RecentMemory(V, S, Q, N) \
  V(uint32_t, robot_id)                     \
  V(uint64_t, memory_id)                    \
  V(uint64_t, controller_version)           \
  N(SensorActionPair, pairs)

#define SHOAL_WIRE_LearnRequest(V, S, Q, N) \
  V(uint32_t, robot_id)                     \
  V(uint64_t, request_id)                   \
  V(uint64_t, memory_id)                    \
  S(algorithm)                              \
  S(parameters)                             \
  V(uint64_t, seed)                         \
  V(uint64_t, version)                      \
  V(uint64_t, base_version)                 \
  V(uint64_t, effective_tick)               \
  V(uint64_t, restore_version)              \
  V(bool, handed_on)

#define SHOAL_WIRE_LearnStatus(V, S, Q, N) \
  V(uint32_t, robot_id)                    \
  V(uint64_t, request_id)                  \
  V(LearnState, state)                     \
  V(uint32_t, generation)                  \
  V(double, best_fitness)                  \
  V(uint64_t, controller_version)          \
  S(worker)                                \
  S(message)

#define SHOAL_WIRE_RobotClaim(V, S, Q, N) \
  V(uint64_t, claimant)                   \
  S(instance)                             \
  V(uint32_t, first_id)                   \
  V(uint32_t, last_id)                    \
  V(uint32_t, claimed_id)

#define SHOAL_WIRE_FarmWorker(V, S, Q, N) \
  V(uint32_t, worker_id)                  \
  S(instance)                             \
  V(uint64_t, beat)                       \
  V(uint32_t, spooled)                    \
  V(uint32_t, owned)                      \
  V(uint64_t, running_request)            \
  V(uint32_t, generation)                 \
  V(uint64_t, done)                       \
  V(uint64_t, failed)                     \
  V(bool, stopping)                       \
  V(bool, ready)                          \
  Q(uint64_t, done_requests)

#define SHOAL_WIRE_SensorBatch(V, S, Q, N) \
  V(uint32_t, host_id)                     \
  V(uint64_t, tick)                        \
  N(SensorReading, readings)

#define SHOAL_WIRE_ActionBatch(V, S, Q, N) \
  V(uint32_t, host_id)                     \
  V(uint64_t, tick)                        \
  N(ActionCommand, actions)

// Every top-level (topic) type, then the nested ones: X(Name).
#define SHOAL_WIRE_TOPIC_TYPES(X) \
  X(SensorReading)                \
  X(ActionCommand)                \
  X(Pose)                         \
  X(LeaderCommand)                \
  X(WorldClock)                   \
  X(FormationAssignment)          \
  X(Controller)                   \
  X(RobotStatus)                  \
  X(RecentMemory)                 \
  X(LearnRequest)                 \
  X(LearnStatus)                  \
  X(FarmWorker)                   \
  X(RobotClaim)                   \
  X(SensorBatch)                  \
  X(ActionBatch)
#define SHOAL_WIRE_NESTED_TYPES(X) \
  X(BandReading)                   \
  X(SensorActionPair)

#define SHOAL_WIRE_DECL_V(type, name) type name{};
#define SHOAL_WIRE_DECL_S(name) std::string name;
#define SHOAL_WIRE_DECL_Q(elem, name) std::vector<elem> name;
#define SHOAL_WIRE_DECL_N(elem, name) std::vector<elem> name;
#define SHOAL_WIRE_DECL_STRUCT(T)                                                                    \
  struct T {                                                                                        \
    SHOAL_WIRE_##T(SHOAL_WIRE_DECL_V, SHOAL_WIRE_DECL_S, SHOAL_WIRE_DECL_Q, SHOAL_WIRE_DECL_N)      \
    bool operator==(const T&) const = default;                                                      \
  };

SHOAL_WIRE_NESTED_TYPES(SHOAL_WIRE_DECL_STRUCT)
SHOAL_WIRE_TOPIC_TYPES(SHOAL_WIRE_DECL_STRUCT)

// Identifies a topic type at run time (the backends' type tables).
enum class TypeId : int {
#define SHOAL_WIRE_ENUM(T) k##T,
  SHOAL_WIRE_TOPIC_TYPES(SHOAL_WIRE_ENUM)
#undef SHOAL_WIRE_ENUM
};

template <class T>
struct TypeOf;
#define SHOAL_WIRE_TYPEOF(T)                                 \
  template <>                                               \
  struct TypeOf<T> {                                        \
    static constexpr TypeId id = TypeId::k##T;              \
    static constexpr const char* name = "shoal::wire::" #T; \
  };
SHOAL_WIRE_TOPIC_TYPES(SHOAL_WIRE_TYPEOF)
#undef SHOAL_WIRE_TYPEOF

// The key of a sample, as one integer (robot id, or request id; RecentMemory
// combines robot and memory id). The in-memory transport keeps the last
// sample per key with it.
inline uint64_t KeyOf(const SensorReading& s) { return s.robot_id; }
inline uint64_t KeyOf(const ActionCommand& s) { return s.robot_id; }
inline uint64_t KeyOf(const Pose& s) { return s.robot_id; }
inline uint64_t KeyOf(const LeaderCommand& s) { return s.robot_id; }
inline uint64_t KeyOf(const WorldClock& s) { return s.world_id; }
inline uint64_t KeyOf(const FormationAssignment& s) { return s.robot_id; }
inline uint64_t KeyOf(const Controller& s) { return s.robot_id; }
inline uint64_t KeyOf(const RobotStatus& s) { return s.robot_id; }
inline uint64_t KeyOf(const RecentMemory& s) { return (uint64_t{s.robot_id} << 40) ^ s.memory_id; }
inline uint64_t KeyOf(const LearnRequest& s) { return s.request_id; }
inline uint64_t KeyOf(const LearnStatus& s) { return s.request_id; }
inline uint64_t KeyOf(const FarmWorker& s) { return s.worker_id; }
inline uint64_t KeyOf(const RobotClaim& s) { return s.claimant; }
inline uint64_t KeyOf(const SensorBatch& s) { return s.host_id; }
inline uint64_t KeyOf(const ActionBatch& s) { return s.host_id; }

}  // namespace shoal::msg
