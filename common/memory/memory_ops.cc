#include "common/memory/memory_ops.h"

#include <algorithm>
#include <cmath>

namespace shoal::memory {

Relative RelativeNormalise(double left, double right) {
  const double big = std::max(left, right);
  if (!(big > 0)) return {0, 0};
  return {left / big, right / big};
}

SensorActionPair Mirror(const SensorActionPair& p) {
  SensorActionPair m = p;
  std::swap(m.left, m.right);
  m.action = static_cast<int8_t>(-p.action);
  m.turn = -p.turn;
  m.has_pose = false;
  m.x = m.y = m.heading = 0;
  return m;
}

std::vector<SensorActionPair> WithMirrors(std::span<const SensorActionPair> pairs) {
  std::vector<SensorActionPair> out(pairs.begin(), pairs.end());
  out.reserve(2 * pairs.size());
  if (pairs.empty()) return out;
  // One tick left out between the episodes, so that a learner that needs
  // consecutive ticks never joins them.
  const uint64_t tick_shift = pairs.back().tick - pairs.front().tick + 2;
  const double step = pairs.size() > 1 ? (pairs.back().time - pairs.front().time) / static_cast<double>(pairs.size() - 1) : 0;
  const double time_shift = pairs.back().time - pairs.front().time + 2 * step;
  for (const auto& p : pairs) {
    SensorActionPair m = Mirror(p);
    m.tick += tick_shift;
    m.time += time_shift;
    out.push_back(m);
  }
  return out;
}

MemoryStats Summarise(std::span<const SensorActionPair> pairs, const MemoryStatsParams& p) {
  MemoryStats s;
  s.pairs = pairs.size();
  if (pairs.empty()) return s;
  s.intensity_min = HUGE_VAL;
  s.intensity_max = -HUGE_VAL;
  double sum = 0;
  size_t usable = 0;
  for (size_t i = 0; i < pairs.size(); ++i) {
    const auto& q = pairs[i];
    ++s.actions[ActionIndex(q.action)];
    s.intensity_min = std::min(s.intensity_min, q.intensity);
    s.intensity_max = std::max(s.intensity_max, q.intensity);
    sum += q.intensity;
    const double big = std::max(q.left, q.right);
    if (big > 0 && std::abs(q.left - q.right) / big >= p.usable_difference) ++usable;
    if (q.has_pose) ++s.with_pose;
    if (i + 1 < pairs.size()) {
      const double next = pairs[i + 1].intensity;
      if (next > q.intensity) ++s.rising;
      else if (next < q.intensity) ++s.dropping;
      else ++s.stable;
    }
  }
  s.intensity_mean = sum / static_cast<double>(pairs.size());
  s.usable_fraction = static_cast<double>(usable) / static_cast<double>(pairs.size());
  s.seconds = pairs.back().time - pairs.front().time;
  return s;
}

const char* ActionName(int8_t a) { return a < 0 ? "left" : a > 0 ? "right" : "straight"; }

std::vector<SensorActionPair> WithoutAction(std::span<const SensorActionPair> pairs, int8_t action) {
  std::vector<SensorActionPair> out;
  for (const auto& p : pairs)
    if (p.action != action) out.push_back(p);
  return out;
}

}  // namespace shoal::memory
