// What learners do to a recent memory before they learn from it: the relative
// normalisation of §4.3, the sensor mirroring of §5.4, and the statistics that
// say whether a memory holds enough to learn from (§5.2).
#pragma once

#include <array>
#include <span>
#include <vector>

#include "common/memory/recent_memory.h"

namespace shoal::memory {

// §4.3: divide both ears by the louder one, leaving direction and dropping
// range. Both zero stays zero.
struct Relative {
  double left = 0, right = 0;
};
Relative RelativeNormalise(double left, double right);

// §5.4: the pair the other side of the robot would have lived: ears swapped,
// left and right actions (and the continuous turn) exchanged. Straight stays
// straight; intensity, speed, tick and time are kept. A mirrored pair was
// never lived, so it has no pose.
SensorActionPair Mirror(const SensorActionPair& p);
// The pairs followed by their mirror images (2n pairs). The mirrored copy is
// a second episode after the first: its ticks and times continue from the
// last pair, one tick left out, so the memory stays in time order and the
// learners (which use only consecutive ticks) never join the two.
std::vector<SensorActionPair> WithMirrors(std::span<const SensorActionPair> pairs);

// The memory without the pairs of one action: an incomplete memory (the
// dissertation's assumption 3) made on purpose. The ticks stay, so learners see the
// holes as gaps and never join across them.
std::vector<SensorActionPair> WithoutAction(std::span<const SensorActionPair> pairs, int8_t action);

struct MemoryStatsParams {
  // A pair has a usable left/right difference when |L - R| / max(L, R) is at
  // least this; the dissertation's purposeful explorer treats 5 % as "about equal".
  double usable_difference = 0.05;
};

struct MemoryStats {
  size_t pairs = 0;
  std::array<size_t, 3> actions{};  // left, straight, right
  double intensity_min = 0, intensity_max = 0, intensity_mean = 0;
  double usable_fraction = 0;  // pairs with a usable left/right difference
  // Steps where the goal parameter rose / fell / stayed (I[t+1] vs I[t]).
  size_t rising = 0, dropping = 0, stable = 0;
  double seconds = 0;  // time spanned
  size_t with_pose = 0;
};
MemoryStats Summarise(std::span<const SensorActionPair> pairs, const MemoryStatsParams& p = {});

// Index 0..2 of an action -1..1.
inline size_t ActionIndex(int8_t a) { return static_cast<size_t>(a + 1); }
const char* ActionName(int8_t a);

}  // namespace shoal::memory
