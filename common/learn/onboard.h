// Onboard estimation (§4.2.3), supervised with a human in the loop: the
// samples a teacher labelled with the sector the source was in (shoal explore
// --teach) are the training set as they stand — the reading, and the sector
// as the action — and the network learns to name the sector, which is
// the direction to turn. The dissertation's robots were steered by such networks
// before any automated learning existed.
#pragma once

#include <array>
#include <span>

#include "common/learn/learn.h"
#include "common/memory/recent_memory.h"

namespace shoal::learn {

struct OnboardParams {
  bool mirror = true;  // a teacher who skipped a side is covered by the other (§5.4)
  bool operator==(const OnboardParams&) const = default;
};

struct OnboardStats {
  std::array<size_t, 3> per_sector{};  // samples labelled left, front, right
  size_t mirrored = 0;
};

TrainingSet OnboardSet(std::span<const memory::SensorActionPair> samples, const OnboardParams& p,
                       OnboardStats* stats = nullptr);

}  // namespace shoal::learn
