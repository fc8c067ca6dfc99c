// Reactive learning from sensor/action pairs (§5.3, fig 5.4). The intensity
// filter keeps the pairs after which the energy at the ears (L + R) clearly
// rose — positive examples, the action taken was right — or clearly fell —
// negative examples, another action would have been better. Pairs in between
// say nothing and are dropped. The network sees the current reading only.
//
// The dissertation compares T(0) with T(1), one sample of its ~20 Hz listener apart;
// here `step` pairs apart, and the action must have been held from T(0) to
// T(1) for the change to be its effect.
#pragma once

#include <span>

#include "common/learn/learn.h"
#include "common/memory/recent_memory.h"

namespace shoal::learn {

struct ReactiveParams {
  double threshold = 0.2;  // relative energy change that counts (the dissertation: 20-30 %)
  int step = 10;           // pairs between T(0) and T(1)
  bool positives_only = false;
  bool mirror = true;      // §5.4
  void Validate() const;
  bool operator==(const ReactiveParams&) const = default;
};

struct ReactiveStats {
  size_t pairs = 0, positive = 0, negative = 0, neutral = 0, action_changed = 0, gaps = 0, mirrored = 0;
};

TrainingSet ReactiveSet(std::span<const memory::SensorActionPair> memory, const ReactiveParams& p,
                        ReactiveStats* stats = nullptr);

}  // namespace shoal::learn
