// An FFNN as a controller (§3.4, §4.2.3, §5.5): the ears' intensities
// (L, R, or L, R, I with I the mean of the two), optionally relative to the
// louder ear (§4.3), through an input window of the last k readings when the
// network is non-reactive, into the network; outputs become an action.
//  - continuous nets: output 0 in [-1, 1] scales the body's max turn per step
//    (positive = left), output 1 in [-1, 1] maps to speed (out + 1) / 2 * top;
//  - winner-take-all nets: output 0/1/2 = left / straight / right by
//    `degrees_per_turn` at the cruise speed.
#pragma once

#include <memory>

#include "common/control/controller.h"
#include "common/nn/network.h"

namespace shoal::control {

struct NetworkControllerParams {
  double degrees_per_turn = 5.0;  // winner-take-all nets only
  double cruise_fraction = 1.0;   // winner-take-all nets only
  bool relative = false;          // divide L and R by the louder one first (§4.3); I stays raw
};

class NetworkController final : public Controller {
 public:
  // Throws std::invalid_argument if the network does not read 2 or 3 values
  // per reading or its outputs do not fit its output kind.
  NetworkController(std::shared_ptr<const nn::Network> net, const BodyLimits& body,
                    const NetworkControllerParams& p = {});
  sim::Action Act(const sim::SensorReading& reading) override;
  void Reset() override { window_.Reset(); }
  std::string name() const override { return "network"; }
  const nn::Network& network() const { return *net_; }

 private:
  std::shared_ptr<const nn::Network> net_;
  BodyLimits body_;
  NetworkControllerParams p_;
  nn::InputWindow window_;
};

}  // namespace shoal::control
