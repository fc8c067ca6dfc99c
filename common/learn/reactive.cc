#include "common/learn/reactive.h"

#include "common/base/check.h"
#include "common/memory/memory_ops.h"

namespace shoal::learn {

void ReactiveParams::Validate() const {
  SHOAL_THROW_UNLESS(threshold > 0 && threshold < 1, "threshold = " + std::to_string(threshold) + ": expected 0 < threshold < 1");
  SHOAL_THROW_UNLESS(step >= 1, "step = " + std::to_string(step) + ": expected >= 1 pair");
}

TrainingSet ReactiveSet(std::span<const memory::SensorActionPair> m, const ReactiveParams& p, ReactiveStats* stats) {
  p.Validate();
  const auto step = static_cast<size_t>(p.step);
  SHOAL_THROW_UNLESS(m.size() > step, "memory has " + std::to_string(m.size()) + " pairs; the reactive learner needs more than step = " +
                                          std::to_string(p.step));
  TrainingSet set;
  set.history = 1;
  set.reading_size = 2;
  ReactiveStats st;
  st.pairs = m.size();
  for (size_t j = 0; j + step < m.size(); ++j) {
    bool held = true;
    for (size_t k = j + 1; k < j + step && held; ++k) held = m[k].action == m[j].action;
    if (!held) {
      ++st.action_changed;
      continue;
    }
    if (m[j + step].tick != m[j].tick + step) {
      ++st.gaps;  // a missed reading or an episode boundary in between
      continue;
    }
    const double e0 = m[j].left + m[j].right, e1 = m[j + step].left + m[j + step].right;
    TrainingExample e{{m[j].left, m[j].right}, m[j].action, false, "positive", false};
    if (e1 > e0 * (1 + p.threshold)) {
      ++st.positive;
    } else if (e1 < e0 * (1 - p.threshold) && !p.positives_only) {
      e.negative = true;
      e.set = "negative";
      ++st.negative;
    } else {
      ++st.neutral;
      continue;
    }
    set.examples.push_back(std::move(e));
  }
  if (p.mirror) st.mirrored = AppendMirrors(set);
  if (stats) *stats = st;
  return set;
}

}  // namespace shoal::learn
