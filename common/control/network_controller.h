// An FFNN as a controller (§3.4, §4.2.3, §5.5): the ears' intensities
// (L, R, or L, R, I with I the mean of the two), through an input window of
// the last k readings when the network is non-reactive, transformed as the
// network's shape says (raw, or relative as in §4.3), into the network;
// outputs become an action.
//  - continuous nets: output 0 in [-1, 1] scales the body's max turn per step
//    (positive = left), output 1 in [-1, 1] maps to speed (out + 1) / 2 * top;
//  - winner-take-all nets: output 0/1/2 = left / straight / right by
//    `degrees_per_turn` at the cruise speed.
#pragma once

#include <algorithm>
#include <memory>

#include "common/base/arith.h"
#include "common/control/controller.h"
#include "common/nn/network.h"

namespace shoal::control {

struct NetworkControllerParams {
  double degrees_per_turn = 5.0;  // winner-take-all nets only
  double cruise_fraction = 1.0;   // winner-take-all nets only
  double stop_intensity = 1.0;    // winner-take-all nets: stop when the mean ear is louder (§4.2.1's rule;
                                  // the dissertation left speed to the operator)
  // Winner-take-all nets: hysteresis in the action choice. Another output
  // takes over from the last action only when it beats that action's output
  // by this fraction of the output range; 0 = plain winner-take-all. Near-ties
  // flipping on ear noise are what makes a learned follower chatter.
  double switch_margin = 0.0;
};

class NetworkController final : public Controller {
 public:
  // Throws std::invalid_argument if the network does not read 2 or 3 values
  // per reading or its outputs do not fit its output kind.
  NetworkController(std::shared_ptr<const nn::Network> net, const BodyLimits& body,
                    const NetworkControllerParams& p = {});
  sim::Action Act(const sim::SensorReading& reading) override;
  void Reset() override {
    window_.Reset();
    last_choice_ = -1;
  }
  std::string name() const override { return "network"; }
  const nn::Network& network() const { return *net_; }
  // A continuous net's outputs y[0..1] as an action (see the top of this file).
  static sim::Action ContinuousAction(const double* y, const nn::NetworkShape& shape, const BodyLimits& body) {
    const double span = shape.output_max - shape.output_min;
    const double speed01 = (y[1] - shape.output_min) / span;
    return {Clamp(y[0], -1.0, 1.0) * body.max_turn_per_step, speed01 * body.top_speed};
  }

 private:
  std::shared_ptr<const nn::Network> net_;
  BodyLimits body_;
  NetworkControllerParams p_;
  nn::InputWindow window_;
  std::vector<double> inputs_;  // the window after the network's input transform
  int last_choice_ = -1;        // winner-take-all: the action chosen last tick; -1 none yet
};

}  // namespace shoal::control
