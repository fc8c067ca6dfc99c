#include "common/anytime/deliberator.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace shoal::anytime {
namespace {

void Check(bool ok, const char* field, const char* expected) {
  if (!ok) throw std::invalid_argument(std::string("anytime.") + field + ": expected " + expected);
}

}  // namespace

GoalMetric::GoalMetric(const GoalParams& p, double dt)
    : alpha_(1.0 - std::exp(-dt / p.smoothing_s)), trend_alpha_(1.0 - std::exp(-dt / p.trend_s)), dt_(dt) {}

void GoalMetric::Add(double left, double right) {
  const double x = 0.5 * (left + right);
  if (samples_++ == 0) {
    level_ = x;  // start at the first reading, not at 0: a rise from 0 is no trend
    return;
  }
  const double before = level_;
  level_ += alpha_ * (x - level_);
  trend_ += trend_alpha_ * ((level_ - before) / dt_ - trend_);
}

void DeliberatorParams::Validate() const {
  Check(goal.smoothing_s > 0 && goal.smoothing_s <= 600, "goal.smoothing_s", "0 < s <= 600");
  Check(goal.trend_s > 0 && goal.trend_s <= 600, "goal.trend_s", "0 < s <= 600");
  Check(low_level >= 0 && std::isfinite(low_level), "low_level", "a level >= 0");
  Check(lost_level >= 0 && lost_level <= low_level, "lost_level", "0 <= lost_level <= low_level");
  Check(low_s > 0 && low_s <= 3600, "low_s", "0 < s <= 3600");
  Check(low_fraction >= 0 && low_fraction < 1, "low_fraction", "0 <= f < 1 (0: no relative rule)");
  Check(reference_s > 0 && reference_s <= 3600, "reference_s", "0 < s <= 3600");
  Check(lost_s > 0 && lost_s <= 3600, "lost_s", "0 < s <= 3600");
  Check(warmup_s >= 0 && warmup_s <= 86400, "warmup_s", "0 <= s <= 86400");
  Check(record_s > 0 && record_s <= 3600, "record_s", "0 < s <= 3600");
  Check(farm_timeout_s > 0 && farm_timeout_s <= 86400, "farm_timeout_s", "0 < s <= 86400");
  Check(probation_s > 0 && probation_s <= 3600, "probation_s", "0 < s <= 3600");
  Check(probation_tolerance >= 0 && probation_tolerance < 1, "probation_tolerance", "0 <= t < 1");
  Check(settle_s >= 0 && settle_s <= 3600, "settle_s", "0 <= s <= 3600");
  Check(lockstep_delay_s >= 0 && lockstep_delay_s <= 3600, "lockstep_delay_s", "0 <= s <= 3600");
  Check(upload_retry_s > 0 && upload_retry_s <= 600, "upload_retry_s", "0 < s <= 600");
  Check(hold_ack_s > 0 && hold_ack_s <= 3600, "hold_ack_s", "0 < s <= 3600");
  Check(hold_max_s >= hold_ack_s && hold_max_s <= 86400, "hold_max_s", "hold_ack_s <= s <= 86400");
  Check(!learner.empty(), "learner", "a learner's name (shoal learn --list)");
  Check(!onboard_learner.empty(), "onboard_learner", "a learner's name (shoal learn --list)");
}

const char* PhaseName(Phase p) {
  switch (p) {
    case Phase::kWaiting: return "waiting";
    case Phase::kWatching: return "watching";
    case Phase::kRecording: return "recording";
    case Phase::kAsking: return "asking";
    case Phase::kLearningOnboard: return "learning onboard";
    case Phase::kProbation: return "probation";
  }
  return "?";
}

const char* StepName(Step s) {
  switch (s) {
    case Step::kNone: return "none";
    case Step::kNoticed: return "noticed";
    case Step::kAsk: return "ask";
    case Step::kLearnOnboard: return "learn onboard";
    case Step::kKeep: return "keep";
    case Step::kRollBack: return "roll back";
    case Step::kGaveUp: return "gave up";
  }
  return "?";
}

Deliberator::Deliberator(const DeliberatorParams& p, double dt) : p_(p), dt_(dt), goal_(p.goal, dt > 0 ? dt : 1) {
  if (!(dt > 0)) throw std::invalid_argument("anytime: dt must be > 0");
  p_.Validate();
  recent_.assign(std::max<uint64_t>(1, Ticks(p.probation_s)), 0.0);
  reference_alpha_ = 1.0 - std::exp(-dt / p.reference_s);
}

uint64_t Deliberator::Ticks(double s) const { return static_cast<uint64_t>(std::llround(s / dt_)); }

bool Deliberator::Failing(uint64_t tick) const {
  return (low_since_ != UINT64_MAX && tick - low_since_ >= Ticks(p_.low_s)) ||
         (lost_since_ != UINT64_MAX && tick - lost_since_ >= Ticks(p_.lost_s));
}

Step Deliberator::Notice(uint64_t tick, const std::string& reason) {
  if (!p_.enabled || !started_ || (phase_ != Phase::kWatching && phase_ != Phase::kWaiting) || tick < quiet_until_)
    return Step::kNone;
  phase_ = Phase::kRecording;
  since_ = tick;
  failing_sum_ = 0;
  failing_n_ = 0;
  record_start_ = tick;
  reason_ = reason;
  return Step::kNoticed;
}

Step Deliberator::OnReading(uint64_t tick, double left, double right) {
  if (!started_) {
    started_ = true;
    quiet_until_ = tick + Ticks(p_.warmup_s);
    phase_ = Phase::kWatching;
  }
  goal_.Add(left, right);
  const double level = goal_.level();
  const bool low = level < p_.low_level || (have_reference_ && level < p_.low_fraction * reference_);
  low_since_ = low ? (low_since_ == UINT64_MAX ? tick : low_since_) : UINT64_MAX;
  // The reference follows the level while the robot watches and all is
  // well, so a slow change of the world is the new normal, a fast one a failure.
  if ((phase_ == Phase::kWatching || phase_ == Phase::kWaiting) && !low) {
    reference_ = have_reference_ ? reference_ + reference_alpha_ * (level - reference_) : level;
    have_reference_ = true;
  }
  lost_since_ = level < p_.lost_level ? (lost_since_ == UINT64_MAX ? tick : lost_since_) : UINT64_MAX;
  if (phase_ == Phase::kRecording || phase_ == Phase::kAsking || phase_ == Phase::kLearningOnboard) {
    failing_sum_ += level;
    ++failing_n_;
  }
  if (phase_ != Phase::kProbation) {
    recent_sum_ += level - recent_[recent_next_];
    recent_[recent_next_] = level;
    recent_next_ = (recent_next_ + 1) % recent_.size();
    recent_size_ = std::min(recent_size_ + 1, recent_.size());
  }
  if (!p_.enabled) return Step::kNone;
  switch (phase_) {
    case Phase::kWaiting:
    case Phase::kWatching:
      if (tick < quiet_until_ || !Failing(tick)) return Step::kNone;
      phase_ = Phase::kRecording;
      since_ = tick;
      failing_sum_ = 0;
      failing_n_ = 0;
      // What it lived since the failure began is the experience to learn from.
      record_start_ = std::min(low_since_, lost_since_);
      reason_ = lost_since_ != UINT64_MAX && tick - lost_since_ >= Ticks(p_.lost_s)
                    ? "leader lost: level " + std::to_string(level) + " below " + std::to_string(p_.lost_level)
                    : "level " + std::to_string(level) + " below " +
                          (level < p_.low_level ? std::to_string(p_.low_level)
                                                : std::to_string(p_.low_fraction) + " x its reference " +
                                                      std::to_string(reference_)) +
                          " for " + std::to_string(p_.low_s) + " s";
      return Step::kNoticed;
    case Phase::kRecording:
      if (tick - since_ < Ticks(p_.record_s)) return Step::kNone;
      reason_ = "recorded " + std::to_string(p_.record_s) + " s";
      return Step::kAsk;
    case Phase::kAsking:
      if (tick - since_ < Ticks(p_.farm_timeout_s)) return Step::kNone;
      if (!p_.onboard_fallback) {
        reason_ = "no controller from the farm in " + std::to_string(p_.farm_timeout_s) + " s; watching again";
        GaveUp(tick);
        return Step::kGaveUp;
      }
      reason_ = "no controller from the farm in " + std::to_string(p_.farm_timeout_s) + " s";
      return Step::kLearnOnboard;
    case Phase::kLearningOnboard:
      return Step::kNone;
    case Phase::kProbation: {
      probation_sum_ += level;
      ++probation_n_;
      probation_mean_ = probation_sum_ / static_cast<double>(probation_n_);
      // The early verdicts are for a controller that lost what the robot
      // still had at the switch. One that takes over a robot already failing
      // (its leader slipping away while it recorded) needs seconds to turn it
      // round, and the level goes on falling meanwhile: it is judged at the
      // probation's end (measured: services/README.md, the
      // changing-environment experiment).
      const bool held = level_at_switch_ >= std::max(p_.low_level, p_.low_fraction * baseline_);
      const bool lost = held && lost_since_ != UINT64_MAX && tick - lost_since_ >= Ticks(p_.lost_s);
      // Far below what the robot had before the switch: as much a failure as
      // one noticed while watching, and not worth the rest of the probation.
      worse_since_ = held && level < p_.low_fraction * baseline_ ? std::min(worse_since_, tick) : UINT64_MAX;
      const bool worse = worse_since_ != UINT64_MAX && tick - worse_since_ >= Ticks(p_.low_s);
      const bool over = tick - since_ >= Ticks(p_.probation_s);
      if (!lost && !worse && !over) return Step::kNone;
      const bool keep = !lost && !worse && probation_mean_ >= (1.0 - p_.probation_tolerance) * baseline_;
      reason_ = lost    ? "leader lost on probation (level " + std::to_string(level) + ")"
                : worse ? "level " + std::to_string(level) + " on probation, below " + std::to_string(p_.low_fraction) +
                              " x " + std::to_string(baseline_) + " before, for " + std::to_string(p_.low_s) + " s"
                        : "probation mean level " + std::to_string(probation_mean_) + (keep ? " >= " : " < ") +
                           std::to_string(1.0 - p_.probation_tolerance) + " x " + std::to_string(baseline_) +
                           " before";
      phase_ = Phase::kWatching;
      quiet_until_ = tick + Ticks(p_.settle_s);
      low_since_ = lost_since_ = UINT64_MAX;
      return keep ? Step::kKeep : Step::kRollBack;
    }
  }
  return Step::kNone;
}

void Deliberator::Asked(uint64_t tick) {
  phase_ = Phase::kAsking;
  since_ = tick;
}

void Deliberator::LearningOnboard(uint64_t tick) {
  phase_ = Phase::kLearningOnboard;
  since_ = tick;
}

void Deliberator::Reset() { *this = Deliberator(p_, dt_); }

void Deliberator::GaveUp(uint64_t tick) {
  if (phase_ != Phase::kAsking && phase_ != Phase::kLearningOnboard) return;
  phase_ = Phase::kWatching;
  quiet_until_ = tick + Ticks(p_.settle_s);
  low_since_ = lost_since_ = UINT64_MAX;
}

void Deliberator::Applied(uint64_t tick, bool had_previous) {
  if (!p_.enabled || !had_previous || !started_) {
    // Nothing to go back to: the first controller is simply used.
    phase_ = started_ ? Phase::kWatching : Phase::kWaiting;
    quiet_until_ = tick + Ticks(p_.warmup_s);
    low_since_ = lost_since_ = UINT64_MAX;
    return;
  }
  const bool requested = phase_ == Phase::kAsking || phase_ == Phase::kLearningOnboard;
  if (requested && failing_n_ > 0)
    baseline_ = failing_sum_ / static_cast<double>(failing_n_);
  else
    baseline_ = recent_size_ ? recent_sum_ / static_cast<double>(recent_size_) : 0.0;
  level_at_switch_ = goal_.level();
  worse_since_ = UINT64_MAX;
  phase_ = Phase::kProbation;
  since_ = tick;
  probation_sum_ = 0;
  probation_n_ = 0;
  probation_mean_ = 0;
  low_since_ = lost_since_ = UINT64_MAX;
}

}  // namespace shoal::anytime
