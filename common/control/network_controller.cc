#include "common/control/network_controller.h"

#include <algorithm>
#include <cmath>

#include "common/base/check.h"

namespace shoal::control {

NetworkController::NetworkController(std::shared_ptr<const nn::Network> net, const BodyLimits& body,
                                     const NetworkControllerParams& p)
    : net_(std::move(net)),
      body_(body),
      p_(p),
      window_(net_ ? std::max(1, net_->shape().reading_size()) : 2, net_ ? net_->shape().history : 1) {
  SHOAL_THROW_UNLESS(net_ != nullptr, "network controller needs a network");
  const auto& s = net_->shape();
  SHOAL_THROW_UNLESS(s.inputs % s.history == 0 && (s.reading_size() == 2 || s.reading_size() == 3),
                     "network reads " + std::to_string(s.inputs) + " inputs over a history of " +
                         std::to_string(s.history) +
                         "; this controller gives 2 (left, right ear) or 3 (left, right, intensity) per reading");
  if (s.output_kind == nn::OutputKind::kContinuous) {
    SHOAL_THROW_UNLESS(s.outputs == 2, "continuous network has " + std::to_string(s.outputs) +
                                           " outputs; expected 2 (heading, speed adjustment)");
  } else {
    SHOAL_THROW_UNLESS(s.outputs == 3, "winner-take-all network has " + std::to_string(s.outputs) +
                                           " outputs; expected 3 (left, straight, right)");
  }
  inputs_.resize(static_cast<size_t>(s.inputs));
}

sim::Action NetworkController::Act(const sim::SensorReading& r) {
  const double reading[3] = {r.left, r.right, 0.5 * (r.left + r.right)};
  const auto& shape = net_->shape();
  window_.Push(std::span<const double>(reading, static_cast<size_t>(shape.reading_size())));
  nn::TransformWindow(shape.input_transform, shape.reading_size(), window_.inputs(), inputs_);
  if (shape.output_kind == nn::OutputKind::kWinnerTakeAll) {
    int choice = net_->Decide(inputs_);
    if (p_.switch_margin > 0 && last_choice_ >= 0 && choice != last_choice_) {
      double y[3];
      net_->Forward(inputs_, y);
      if (y[choice] - y[last_choice_] <= p_.switch_margin * (shape.output_max - shape.output_min)) choice = last_choice_;
    }
    last_choice_ = choice;
    const double turn = p_.degrees_per_turn * M_PI / 180.0;
    const bool stop = reading[2] > p_.stop_intensity;
    return {choice == 0 ? turn : choice == 2 ? -turn : 0.0, stop ? 0.0 : p_.cruise_fraction * body_.top_speed};
  }
  double y[2];
  net_->Forward(inputs_, y);
  return ContinuousAction(y, shape, body_);
}

}  // namespace shoal::control
