#include "common/learn/onboard.h"

#include "common/base/check.h"

namespace shoal::learn {

TrainingSet OnboardSet(std::span<const memory::SensorActionPair> m, const OnboardParams& p, OnboardStats* stats) {
  SHOAL_THROW_UNLESS(!m.empty(), "no samples: record them with shoal explore --teach");
  TrainingSet set;
  set.history = 1;
  set.reading_size = 2;
  OnboardStats st;
  for (const auto& s : m) {
    set.examples.push_back({{s.left, s.right}, s.action, false, "sector", false});
    ++st.per_sector[static_cast<size_t>(s.action + 1)];
  }
  if (p.mirror) st.mirrored = AppendMirrors(set);
  if (stats) *stats = st;
  return set;
}

}  // namespace shoal::learn
