// The graph observer as a robot runs it (services/robot): built from the
// robot's own recent memory once it has lived `build_after_s` with its
// current controller, fed every pair after that, and forgotten whenever the
// controller changes or a new world starts, since a graph of one
// controller's behaviour would be surprised by another's. A crossing of the
// surprise threshold is a reason to record and ask for learning: the robot
// tells its deliberator (anytime::Deliberator::Notice), before the goal
// metric fails.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "common/observer/graph_observer.h"

namespace shoal::observer {

struct RobotGraphParams {
  bool enabled = false;
  double build_after_s = 60;  // of readings with the current controller
  double skip_s = 10;         // ... of which the first are not built from (a formation forming)
  bool notice = true;         // a crossing of the threshold is noticed as a goal failure is
  learn::ClusterGraphParams graph = DefaultGraphParams();
  ObserverParams observer;    // escape is never taken on a robot: the observer watches, the controller drives
  void Validate() const;      // throws std::invalid_argument naming the field
  bool operator==(const RobotGraphParams&) const = default;
};

class RobotGraph {
 public:
  // Throws std::invalid_argument for bad parameters.
  RobotGraph(const RobotGraphParams& p, double dt, double max_turn_per_step);

  // The controller changed, or a new world began: what was built is forgotten.
  void Restart(uint64_t tick);

  struct Event {
    bool built = false;      // the graph was built at this pair
    bool crossed = false;    // the surprise rate crossed its threshold at this pair
    std::string message;     // for the log: built (with its size), or why it could not be
  };
  // Every pair the robot lives, its action as the robot's memory records it
  // (recoded here with the observer's straight band). When it is time to
  // build, `since(tick)` must give the memory's pairs from that tick on.
  Event Update(const memory::SensorActionPair& pair,
               const std::function<std::vector<memory::SensorActionPair>(uint64_t)>& since);

  const GraphObserver* observer() const { return observer_ ? &*observer_ : nullptr; }
  uint32_t crossings() const { return crossings_; }
  uint32_t builds() const { return builds_; }
  const RobotGraphParams& params() const { return p_; }

 private:
  memory::SensorActionPair Recoded(memory::SensorActionPair q) const;

  RobotGraphParams p_;
  double dt_, straight_band_;
  uint64_t from_tick_ = 0, build_tick_ = 0;
  bool started_ = false;
  std::optional<GraphObserver> observer_;
  bool above_ = false;
  uint32_t crossings_ = 0, builds_ = 0;
};

}  // namespace shoal::observer
