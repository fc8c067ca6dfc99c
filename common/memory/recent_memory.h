// A robot's recent memory (SPEC §7): the last N sensor/action pairs it lived
// through, oldest first, in a fixed-size ring that never allocates after
// construction. Learners (the farm) are fed from it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace shoal::memory {

// The seed's {L, I, R, A}, plus the continuous action and when it happened.
struct SensorActionPair {
  double left = 0, intensity = 0, right = 0;
  int8_t action = 0;  // -1 left, 0 straight, +1 right
  double turn = 0, speed = 0;
  uint64_t tick = 0;
};

class RecentMemory {
 public:
  // Throws std::invalid_argument if capacity is 0.
  explicit RecentMemory(size_t capacity);
  void Record(const SensorActionPair& p);
  size_t size() const { return size_; }
  size_t capacity() const { return ring_.size(); }
  uint64_t recorded() const { return recorded_; }  // ever, including overwritten
  // i-th oldest pair still held, i < size().
  const SensorActionPair& operator[](size_t i) const { return ring_[(head_ + ring_.size() - size_ + i) % ring_.size()]; }
  std::vector<SensorActionPair> Snapshot() const;
  void Clear();

 private:
  std::vector<SensorActionPair> ring_;
  size_t head_ = 0, size_ = 0;  // head_: where the next pair goes
  uint64_t recorded_ = 0;
};

// The discrete action a continuous turn amounts to: a turn of more than
// `straight_band` rad either way is a turn (positive = left).
int8_t DiscreteAction(double turn, double straight_band);

}  // namespace shoal::memory
