// The classic-logic (Braitenberg) follower of §4.2.1, the dissertation's baseline:
// stop if the leader is very loud; go straight if the two ears agree within
// the on-center zone; otherwise turn toward the louder ear.
#pragma once

#include "common/control/controller.h"

namespace shoal::control {

struct ClassicLogicParams {
  double on_center = 0.2;       // |L - R| / max(L, R) below this: straight
  double stop_intensity = 1.0;  // mean ear intensity above this: stop
  double cruise_fraction = 1.0; // of top speed when moving
  double turn_fraction = 1.0;   // of the body's max turn per step
  void Validate() const;
};

class ClassicLogicController final : public Controller {
 public:
  ClassicLogicController(const ClassicLogicParams& p, const BodyLimits& body);
  sim::Action Act(const sim::SensorReading& reading) override;
  std::string name() const override { return "classic"; }

 private:
  ClassicLogicParams p_;
  BodyLimits body_;
};

}  // namespace shoal::control
