// A robot's recent memory (the dissertation's §5.2): the last N
// sensor/action pairs it lived through, oldest first, in a fixed-size ring
// that never allocates after construction. Learners (the farm) are fed from it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace shoal::memory {

// The dissertation's {L, I, R, A}, plus the continuous action and when it happened.
// L and R are what the ears heard, unnormalised: normalisation (§4.3) is a
// learner's choice, and the raw values keep the range information it removes.
// I is the goal parameter, the mean of the two ears.
struct SensorActionPair {
  double left = 0, intensity = 0, right = 0;
  int8_t action = 0;  // -1 left, 0 straight, +1 right (the dissertation's convention)
  double turn = 0, speed = 0;  // what the body was asked for; turn > 0 is left
  uint64_t tick = 0;
  double time = 0;  // s since the memory's clock started
  // Ground truth, known only in the simulator: kept for plots, never learned from.
  bool has_pose = false;
  double x = 0, y = 0, heading = 0;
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
// `straight_band` rad either way is a turn (positive turn = left = -1).
int8_t DiscreteAction(double turn, double straight_band);

}  // namespace shoal::memory
