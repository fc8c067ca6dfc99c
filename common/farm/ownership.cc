#include "common/farm/ownership.h"

#include <algorithm>
#include <stdexcept>

namespace shoal::farm {
namespace {

uint64_t Mix(uint64_t x) {
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ULL;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebULL;
  x ^= x >> 31;
  return x;
}

uint64_t Weight(uint64_t request_id, uint32_t worker) { return Mix(Mix(request_id) ^ (0x9e3779b97f4a7c15ULL * (worker + 1))); }

}  // namespace

uint32_t OwnerOf(uint64_t request_id, const std::vector<uint32_t>& live) {
  if (live.empty()) throw std::invalid_argument("OwnerOf: no live worker");
  uint32_t best = live.front();
  for (uint32_t w : live)
    if (Weight(request_id, w) > Weight(request_id, best) || (Weight(request_id, w) == Weight(request_id, best) && w < best))
      best = w;
  return best;
}

std::vector<uint32_t> Succession(uint64_t request_id, std::vector<uint32_t> live) {
  std::sort(live.begin(), live.end(), [&](uint32_t a, uint32_t b) {
    const uint64_t wa = Weight(request_id, a), wb = Weight(request_id, b);
    return wa != wb ? wa > wb : a < b;
  });
  return live;
}

void Membership::Heard(uint32_t worker, int64_t now_ns, bool stopping) {
  if (worker == self_) return;
  seen_[worker] = {now_ns, stopping};
}

std::vector<uint32_t> Membership::Live(int64_t now_ns) const {
  std::vector<uint32_t> live{self_};
  for (const auto& [id, s] : seen_)
    if (!s.stopping && now_ns - s.at <= deadline_ns_) live.push_back(id);
  std::sort(live.begin(), live.end());
  return live;
}

}  // namespace shoal::farm
