#include "common/control/explorers.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "common/base/check.h"

namespace shoal::control {

void ExplorerParams::Validate() const {
  auto fraction = [](const char* name, double v) {
    SHOAL_THROW_UNLESS(v > 0 && v <= 1, std::string(name) + " = " + std::to_string(v) + ": expected (0, 1] (explorer)");
  };
  fraction("turn_fraction", turn_fraction);
  fraction("purposeful_turn_fraction", purposeful_turn_fraction);
  fraction("cruise_fraction", cruise_fraction);
  SHOAL_THROW_UNLESS(random_min_hold > 0 && random_max_hold >= random_min_hold,
                     "random_min_hold_s/random_max_hold_s: expected 0 < min <= max");
  SHOAL_THROW_UNLESS(equal_margin >= 0 && equal_margin < 1, "equal_margin: expected [0, 1)");
  SHOAL_THROW_UNLESS(decide_every >= 1, "decide_every: expected >= 1 tick");
  ParsePattern(pattern);
}

std::vector<PatternStep> ParsePattern(const std::string& text) {
  std::vector<PatternStep> out;
  std::istringstream in(text);
  std::string tok;
  while (in >> tok) {
    const char c = tok[0];
    const int8_t a = c == 'L' ? -1 : c == 'S' ? 0 : c == 'R' ? 1 : 2;
    char* end = nullptr;
    const double s = tok.size() > 1 ? std::strtod(tok.c_str() + 1, &end) : 0;
    if (a == 2 || end == nullptr || *end != '\0' || !(s > 0) || !std::isfinite(s))
      throw std::invalid_argument("pattern step '" + tok + "': expected L, S or R and a positive number of seconds, e.g. S4");
    out.push_back({a, s});
  }
  if (out.empty()) throw std::invalid_argument("pattern = '" + text + "': expected at least one step, e.g. \"S4 L1\"");
  return out;
}

Explorer::Explorer(const ExplorerParams& p, const BodyLimits& body, Rng rng, double turn_fraction)
    : p_(p), turn_fraction_(turn_fraction), body_(body), rng_(rng) {
  p_.Validate();
  SHOAL_THROW_UNLESS(body.max_turn_per_step > 0 && body.top_speed > 0,
                     "explorer: the body must be able to turn and move (max turn per step and top speed > 0)");
}

sim::Action Explorer::Do(int8_t action) {
  current_ = action;
  const double turn = turn_fraction_ * body_.max_turn_per_step;
  return {action < 0 ? turn : action > 0 ? -turn : 0.0, p_.cruise_fraction * body_.top_speed};
}

RandomExplorer::RandomExplorer(const ExplorerParams& p, const BodyLimits& body, double dt, Rng rng)
    : Explorer(p, body, rng, p.turn_fraction), dt_(dt) {
  SHOAL_THROW_UNLESS(dt > 0, "random explorer: dt must be > 0");
}

sim::Action RandomExplorer::Act(const sim::SensorReading&) {
  if (left_ <= 0) {
    current_ = static_cast<int8_t>(static_cast<int>(rng_.UniformInt(p_.no_right_turns ? 2 : 3)) - 1);
    left_ = std::max(1, static_cast<int>(std::lround(rng_.Uniform(p_.random_min_hold, p_.random_max_hold) / dt_)));
  }
  --left_;
  return Do(current_);
}

PatternExplorer::PatternExplorer(const ExplorerParams& p, const BodyLimits& body, double dt, Rng rng)
    : Explorer(p, body, rng, p.turn_fraction), steps_(ParsePattern(p.pattern)), dt_(dt) {
  SHOAL_THROW_UNLESS(dt > 0, "pattern explorer: dt must be > 0");
  SHOAL_THROW_UNLESS(!p.no_right_turns, "no_right_turns: the pattern explorer turns as its pattern says; "
                                        "leave R out of the pattern instead");
}

sim::Action PatternExplorer::Act(const sim::SensorReading&) {
  if (left_ < 0) left_ = std::max(1, static_cast<int>(std::lround(steps_[step_].seconds / dt_)));
  const int8_t a = steps_[step_].action;
  if (--left_ <= 0) {
    step_ = (step_ + 1) % steps_.size();
    left_ = -1;
  }
  return Do(a);
}

PurposefulRandomExplorer::PurposefulRandomExplorer(const ExplorerParams& p, const BodyLimits& body, Rng rng)
    : Explorer(p, body, rng, p.purposeful_turn_fraction) {}

sim::Action PurposefulRandomExplorer::Act(const sim::SensorReading& r) {
  if (ticks_++ % static_cast<uint64_t>(p_.decide_every) != 0) return Do(current_);
  const double l1 = r.left, r1 = r.right;
  const double big = std::max(l1, r1), little = std::min(l1, r1);
  int8_t next;
  if (l1 > l0_ && r1 > r0_ && little * (1.0 + p_.equal_margin) >= big) {
    next = 0;
  } else if (r1 > r0_ || l1 > l0_) {
    next = current_;
  } else {
    next = static_cast<int8_t>(static_cast<int>(rng_.UniformInt(p_.no_right_turns ? 2 : 3)) - 1);
  }
  l0_ = l1;
  r0_ = r1;
  return Do(next);
}

}  // namespace shoal::control
