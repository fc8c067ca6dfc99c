#include "common/control/behavior.h"

#include <algorithm>
#include <cmath>

#include "common/base/check.h"

namespace shoal::control {

void BehaviorParams::Validate() const {
  follow.Validate();
  SHOAL_THROW_UNLESS(follow_level > 0, "follow_level: expected > 0");
  SHOAL_THROW_UNLESS(seek_on_center > 0 && seek_on_center <= follow.on_center,
                     "seek_on_center: expected 0 < zone <= the follow on_center");
  SHOAL_THROW_UNLESS(seek_min_on_center > 0 && seek_min_on_center <= seek_on_center,
                     "seek_min_on_center: expected 0 < zone <= seek_on_center");
  SHOAL_THROW_UNLESS(gradient_window > 0, "gradient_window_s: expected > 0");
  SHOAL_THROW_UNLESS(seek_drop > 0 && seek_drop < 1, "seek_drop: expected a fraction in (0, 1)");
  SHOAL_THROW_UNLESS(search_drop > seek_drop && search_drop < 1, "search_drop: expected seek_drop < drop < 1");
  SHOAL_THROW_UNLESS(fluctuation > 0, "fluctuation: expected > 0");
  SHOAL_THROW_UNLESS(hold_off >= 0, "hold_off_s: expected >= 0");
  SHOAL_THROW_UNLESS(search_turn_fraction > 0 && search_turn_fraction <= 1, "search_turn_fraction: expected (0, 1]");
}

BehaviorController::BehaviorController(const BehaviorParams& p, const BodyLimits& body, double dt)
    : p_(p), body_(body), dt_(dt) {
  p_.Validate();
  SHOAL_THROW_UNLESS(dt > 0, "behavior controller: dt must be > 0");
  SHOAL_THROW_UNLESS(body.max_turn_per_step > 0 && body.top_speed > 0,
                     "behavior controller: the body must be able to turn and move (max turn per step and top speed > 0)");
  window_ = std::max<size_t>(4, static_cast<size_t>(std::llround(p_.gradient_window / dt)));
  history_.assign(window_, 0.0);
  heard_.reserve(static_cast<size_t>(2 * M_PI / (p_.search_turn_fraction * body_.max_turn_per_step)) + 4);
}

const char* BehaviorController::ModeName(Mode m) {
  switch (m) {
    case Mode::kFollow: return "follow";
    case Mode::kSeek: return "seek";
    case Mode::kSearch: return "search";
  }
  return "?";
}

void BehaviorController::Reset() {
  std::fill(history_.begin(), history_.end(), 0.0);
  head_ = filled_ = 0;
  mode_ = Mode::kFollow;
  tick_ = hold_off_until_ = searches_ = 0;
  std::fill(std::begin(ticks_in_), std::end(ticks_in_), 0);
  returning_ = false;
}

sim::Action BehaviorController::Steer(const sim::SensorReading& r, double on_center) const {
  const double loudest = std::max(r.left, r.right);
  if (0.5 * (r.left + r.right) > p_.follow.stop_intensity) return {0.0, 0.0};
  const double speed = p_.follow.cruise_fraction * body_.top_speed;
  if (loudest <= 0 || std::abs(r.left - r.right) / loudest < on_center) return {0.0, speed};
  const double turn = p_.follow.turn_fraction * body_.max_turn_per_step;
  return {r.left > r.right ? turn : -turn, speed};
}

void BehaviorController::StartSearch() {
  mode_ = Mode::kSearch;
  ++searches_;
  turned_ = 0;
  peak_at_ = 0;
  heard_.clear();
  returning_ = false;
}

sim::Action BehaviorController::SearchStep(double intensity) {
  const double step = p_.search_turn_fraction * body_.max_turn_per_step;
  if (!returning_) {
    // The ears hear the bearing reached after the previous step's turn.
    heard_.emplace_back(turned_, std::log(std::max(intensity, 1e-300)));
    if (turned_ + step <= 2 * M_PI) {
      turned_ += step;
      return {step, 0.0};
    }
    // One full turn heard; go back to the loudest bearing, trend removed.
    returning_ = true;
    const double span = heard_.back().first - heard_.front().first;
    const double trend = span > 0 ? (heard_.back().second - heard_.front().second) / span : 0;
    double best = -HUGE_VAL;
    for (const auto& [at, level] : heard_) {
      const double detrended = level - trend * at;
      if (detrended > best) best = detrended, peak_at_ = at;
    }
  }
  // Now facing turned_ (~2 pi = where it began); the peak is peak_at_ of that turn.
  double remaining = std::remainder(peak_at_ - turned_, 2 * M_PI);
  if (std::abs(remaining) <= 0.5 * step) {
    mode_ = Mode::kSeek;
    hold_off_until_ = tick_ + static_cast<uint64_t>(std::llround(p_.hold_off / dt_));
    filled_ = 0;  // the gradient before and during the search means nothing now
    return {remaining, 0.0};
  }
  const double t = std::clamp(remaining, -step, step);
  turned_ += t;
  return {t, 0.0};
}

sim::Action BehaviorController::Act(const sim::SensorReading& r) {
  const double intensity = 0.5 * (r.left + r.right);
  ++tick_;
  history_[head_] = intensity;
  head_ = (head_ + 1) % window_;
  filled_ = std::min(filled_ + 1, window_);

  if (mode_ != Mode::kSearch && filled_ == window_) {
    // Oldest and newest quarters of the window, averaged against noise.
    const size_t q = std::max<size_t>(1, window_ / 4);
    double old_sum = 0, new_sum = 0, sq = 0;
    for (size_t i = 0; i < q; ++i) {
      old_sum += history_[(head_ + i) % window_];
      new_sum += history_[(head_ + window_ - 1 - i) % window_];
    }
    for (size_t i = 1; i < window_; ++i) {
      const double a = history_[(head_ + i - 1) % window_], b = history_[(head_ + i) % window_];
      const double rel = a > 0 ? (b - a) / a : 0;
      sq += rel * rel;
    }
    const double old_mean = old_sum / static_cast<double>(q);
    const double gradient = old_mean > 0 ? (new_sum / static_cast<double>(q) - old_mean) / old_mean : 0;
    const bool fluctuating = std::sqrt(sq / static_cast<double>(window_ - 1)) > p_.fluctuation;
    if (gradient < -p_.search_drop && tick_ >= hold_off_until_) {
      StartSearch();
    } else if (mode_ == Mode::kFollow) {
      if (intensity < p_.follow_level || gradient < -p_.seek_drop || fluctuating) mode_ = Mode::kSeek;
    } else if (intensity >= p_.follow_level && gradient > -0.5 * p_.seek_drop && !fluctuating) {
      mode_ = Mode::kFollow;
    }
  }
  ++ticks_in_[static_cast<int>(mode_)];
  switch (mode_) {
    case Mode::kFollow: return Steer(r, p_.follow.on_center);
    case Mode::kSeek: {
      const double f = std::min(1.0, intensity / p_.follow_level);
      const double zone = p_.seek_min_on_center + f * (p_.seek_on_center - p_.seek_min_on_center);
      return Steer(r, zone);
    }
    case Mode::kSearch: return SearchStep(intensity);
  }
  return {};
}

}  // namespace shoal::control
