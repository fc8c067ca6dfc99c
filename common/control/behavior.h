// The behavior controller of §4.2.2 (fig 4.12): follow, seek and search, one
// active at a time, chosen from the history of the intensity the ears hear.
//
//  - follow: the classic logic of §4.2.1, on-center zone and stop rule;
//  - seek: classic logic with an on-center zone that narrows as the sound
//    weakens (more freedom to turn toward a distant leader, and the
//    oscillation the dissertation saw in figs 5.19-5.20);
//  - search: rotate in place one full turn listening, then turn back to the
//    bearing where the sound was loudest; control then passes to seek and a
//    hold-off timer keeps search from starting again for a while. A leader
//    that moves off during the turn makes the sound fall (or rise) with time
//    as well as with bearing; the turn ends where it began, so the change
//    between its first and last sample is that trend, and it is taken out
//    (linearly in log intensity) before the loudest bearing is chosen.
//
// Transitions (the intensity gradient over `gradient_window` decides all but
// search -> seek): follow -> seek when the sound is weak, falling or
// fluctuating; seek -> follow when it is strong and steady again; follow or
// seek -> search when it falls steeply (the leader was lost).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/control/classic_logic.h"
#include "common/control/controller.h"

namespace shoal::control {

struct BehaviorParams {
  ClassicLogicParams follow;          // the follow behavior's classic logic
  double follow_level = 0.15;         // mean-ear intensity at or above which follow may be active
  double seek_on_center = 0.08;       // seek's zone at follow_level and above (narrower than follow's)...
  double seek_min_on_center = 0.02;   // ...narrowing to this as the sound fades to nothing
  double gradient_window = 1.0;       // s of history the gradient is taken over
  double seek_drop = 0.10;            // relative fall over the window that hands follow to seek
  double search_drop = 0.35;          // relative fall over the window that starts a search
  double fluctuation = 0.08;          // s.d. of relative step changes above which the sound "fluctuates"
  double hold_off = 5.0;              // s after a search before another may start
  double search_turn_fraction = 1.0;  // of the body's max turn per step while searching
  // Throws std::invalid_argument naming the first bad field.
  void Validate() const;
};

class BehaviorController final : public Controller {
 public:
  enum class Mode { kFollow, kSeek, kSearch };
  BehaviorController(const BehaviorParams& p, const BodyLimits& body, double dt);
  sim::Action Act(const sim::SensorReading& reading) override;
  void Reset() override;
  std::string name() const override { return "behavior"; }
  Mode mode() const { return mode_; }
  static const char* ModeName(Mode m);
  // Ticks spent in each mode since construction or Reset().
  const uint64_t* ticks_in_mode() const { return ticks_in_; }
  uint64_t searches() const { return searches_; }

 private:
  sim::Action Steer(const sim::SensorReading& r, double on_center) const;
  void StartSearch();
  sim::Action SearchStep(double intensity);

  BehaviorParams p_;
  BodyLimits body_;
  double dt_;
  size_t window_;
  std::vector<double> history_;  // ring of mean-ear intensities
  size_t head_ = 0, filled_ = 0;
  Mode mode_ = Mode::kFollow;
  uint64_t tick_ = 0, hold_off_until_ = 0, searches_ = 0;
  uint64_t ticks_in_[3] = {0, 0, 0};
  // Search state: how far it has turned, what it heard on the way.
  double turned_ = 0, peak_at_ = 0;
  std::vector<std::pair<double, double>> heard_;  // (turned, log intensity); reserved once
  bool returning_ = false;
};

}  // namespace shoal::control
