#include "common/memory/recent_memory.h"

#include <stdexcept>

namespace shoal::memory {

RecentMemory::RecentMemory(size_t capacity) {
  if (capacity == 0) throw std::invalid_argument("memory_length = 0: expected at least 1 pair");
  ring_.resize(capacity);
}

void RecentMemory::Record(const SensorActionPair& p) {
  ring_[head_] = p;
  head_ = (head_ + 1) % ring_.size();
  if (size_ < ring_.size()) ++size_;
  ++recorded_;
}

std::vector<SensorActionPair> RecentMemory::Snapshot() const {
  std::vector<SensorActionPair> out;
  out.reserve(size_);
  for (size_t i = 0; i < size_; ++i) out.push_back((*this)[i]);
  return out;
}

void RecentMemory::Clear() {
  head_ = size_ = 0;
}

int8_t DiscreteAction(double turn, double straight_band) {
  if (turn > straight_band) return -1;  // positive turn is to the left
  if (turn < -straight_band) return 1;
  return 0;
}

}  // namespace shoal::memory
