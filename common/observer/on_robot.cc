#include "common/observer/on_robot.h"

#include <cmath>
#include <stdexcept>

#include "common/observer/observe.h"

namespace shoal::observer {

void RobotGraphParams::Validate() const {
  auto check = [](bool ok, const char* field, double value, const std::string& expected) {
    if (!ok) throw std::invalid_argument(std::string("graph.") + field + " = " + std::to_string(value) + ": expected " + expected);
  };
  check(std::isfinite(build_after_s) && build_after_s > 0 && build_after_s <= 86400, "build_after_s", build_after_s,
        "0 < s <= 86400");
  check(std::isfinite(skip_s) && skip_s >= 0 && skip_s < build_after_s, "skip_s", skip_s,
        "0 <= s < build_after_s (" + std::to_string(build_after_s) + ")");
  graph.Validate();
  observer.Validate();
}

RobotGraph::RobotGraph(const RobotGraphParams& p, double dt, double max_turn_per_step)
    : p_(p), dt_(dt), straight_band_(kStraightFraction * max_turn_per_step) {
  p_.Validate();
  p_.observer.escape = false;
  if (!(dt > 0)) throw std::invalid_argument("graph: dt = " + std::to_string(dt) + ": expected > 0");
}

void RobotGraph::Restart(uint64_t tick) {
  observer_.reset();
  above_ = false;
  from_tick_ = tick + static_cast<uint64_t>(std::llround(p_.skip_s / dt_));
  build_tick_ = tick + static_cast<uint64_t>(std::llround(p_.build_after_s / dt_));
  started_ = true;
}

memory::SensorActionPair RobotGraph::Recoded(memory::SensorActionPair q) const {
  q.action = memory::DiscreteAction(q.turn, straight_band_);
  return q;
}

RobotGraph::Event RobotGraph::Update(const memory::SensorActionPair& pair,
                                     const std::function<std::vector<memory::SensorActionPair>(uint64_t)>& since) {
  Event e;
  if (!p_.enabled) return e;
  if (!started_) Restart(pair.tick);
  if (!observer_) {
    if (pair.tick + 1 < build_tick_) return e;
    std::vector<memory::SensorActionPair> m = since(from_tick_);
    for (auto& q : m) q = Recoded(q);
    try {
      observer_.emplace(GraphObserver::FromMemory(m, p_.graph, p_.observer, dt_));
      ++builds_;
      e.built = true;
      e.message = "graph observer built from " + std::to_string(m.size()) + " pairs since tick " +
                  std::to_string(from_tick_) + ": " + std::to_string(observer_->experienced()) + " clusters, " +
                  std::to_string(observer_->postulated()) + " postulated";
    } catch (const std::invalid_argument& x) {
      // No graph (a memory with no goal, say): the controller alone, and another try later.
      e.message = std::string("no graph observer (") + x.what() + "); trying again in " +
                  std::to_string(p_.build_after_s) + " s";
      Restart(pair.tick);
    }
    return e;
  }
  const bool above = observer_->Update(Recoded(pair)).surprised;
  e.crossed = above && !above_;
  crossings_ += e.crossed;
  above_ = above;
  return e;
}

}  // namespace shoal::observer
