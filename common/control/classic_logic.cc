#include "common/control/classic_logic.h"

#include <algorithm>
#include <cmath>

#include "common/base/check.h"

namespace shoal::control {

void ClassicLogicParams::Validate() const {
  SHOAL_THROW_UNLESS(on_center > 0 && on_center < 1, "on_center: expected 0 < zone < 1");
  SHOAL_THROW_UNLESS(stop_intensity > 0, "stop_intensity: expected > 0");
  SHOAL_THROW_UNLESS(cruise_fraction > 0 && cruise_fraction <= 1, "cruise_fraction: expected (0, 1] of top speed");
  SHOAL_THROW_UNLESS(turn_fraction > 0 && turn_fraction <= 1, "turn_fraction: expected (0, 1] of the max turn");
}

ClassicLogicController::ClassicLogicController(const ClassicLogicParams& p, const BodyLimits& body)
    : p_(p), body_(body) {
  p_.Validate();
}

sim::Action ClassicLogicController::Act(const sim::SensorReading& r) {
  const double loudest = std::max(r.left, r.right);
  if (0.5 * (r.left + r.right) > p_.stop_intensity) return {0.0, 0.0};
  const double speed = p_.cruise_fraction * body_.top_speed;
  if (loudest <= 0 || std::abs(r.left - r.right) / loudest < p_.on_center) return {0.0, speed};
  const double turn = p_.turn_fraction * body_.max_turn_per_step;
  return {r.left > r.right ? turn : -turn, speed};
}

}  // namespace shoal::control
