#include "common/learn/principle_parts.h"

#include <algorithm>
#include <cmath>

#include "common/base/check.h"

namespace shoal::learn {

const char* PartName(Part p) {
  switch (p) {
    case Part::kRising: return "rising";
    case Part::kStable: return "stable";
    case Part::kDropping: return "dropping";
    case Part::kFluctuating: return "fluctuating";
  }
  return "?";
}

void PrincipleParams::Validate() const {
  SHOAL_THROW_UNLESS(history >= 1 && history <= 64, "history = " + std::to_string(history) + ": expected 1..64 readings");
  SHOAL_THROW_UNLESS(min_run >= 2, "min_run = " + std::to_string(min_run) + ": expected >= 2 pairs");
  SHOAL_THROW_UNLESS(trend_window >= 1, "trend_window = " + std::to_string(trend_window) + ": expected >= 1");
  SHOAL_THROW_UNLESS(stable_band >= 0 && stable_band < 1, "stable_band: expected [0, 1)");
  SHOAL_THROW_UNLESS(borrow_gap >= 0, "borrow_gap: expected >= 0");
  SHOAL_THROW_UNLESS(stride >= 1, "stride = " + std::to_string(stride) + ": expected >= 1");
  SHOAL_THROW_UNLESS(std::isfinite(noise_z) && noise_z >= 0 && noise_z <= 10,
                     "noise_z = " + std::to_string(noise_z) + ": expected 0..10 (0: no smoothing)");
  SHOAL_THROW_UNLESS(max_smoothing >= 0 && max_smoothing <= 500,
                     "max_smoothing = " + std::to_string(max_smoothing) + ": expected 0..500 pairs");
}

double NoiseLevel(std::span<const memory::SensorActionPair> m) {
  std::vector<double> steps;
  steps.reserve(m.size());
  for (size_t i = 1; i < m.size(); ++i) {
    const double a = m[i - 1].intensity, b = m[i].intensity;
    if (m[i].tick != m[i - 1].tick + 1 || !(a + b > 0)) continue;
    steps.push_back(std::abs(b - a) / (0.5 * (a + b)));
  }
  if (steps.empty()) return 0;
  const auto mid = steps.begin() + static_cast<ptrdiff_t>(steps.size() / 2);
  std::nth_element(steps.begin(), mid, steps.end());
  return 1.4826 * *mid / std::sqrt(2.0);
}

int Smoothing(double noise, const PrincipleParams& p) {
  if (p.noise_z == 0 || noise == 0) return 0;
  // The trend compares two means of 2k + 1 pairs whose centres are
  // trend_window apart; the pairs they share cancel, so their difference
  // carries the noise of m = min(trend_window, 2k + 1) pairs from each end:
  // a relative s.d. of sqrt(2 m) noise / (2k + 1).
  for (int k = 0; k < p.max_smoothing; ++k) {
    const double n = 2.0 * k + 1, m = std::min(static_cast<double>(p.trend_window), n);
    if (p.noise_z * std::sqrt(2 * m) * noise / n <= p.stable_band) return k;
  }
  return p.max_smoothing;
}

std::vector<PartRun> Segment(std::span<const memory::SensorActionPair> m, const PrincipleParams& p) {
  p.Validate();
  const size_t n = m.size();
  const auto w = static_cast<size_t>(p.trend_window);
  // Trend at each position: I from here to w pairs on, or from w pairs back
  // where looking on would leave the memory or cross a gap in the ticks.
  auto contiguous = [&](size_t a, size_t b) { return b < n && m[b].tick - m[a].tick == b - a; };
  // I smoothed over 2k+1 pairs, never across a gap in the ticks.
  const auto k = static_cast<size_t>(Smoothing(p.noise_z > 0 ? NoiseLevel(m) : 0, p));
  std::vector<double> level(n);
  for (size_t i = 0; i < n; ++i) level[i] = m[i].intensity;
  if (k > 0) {
    std::vector<size_t> block(n);  // first pair of i's contiguous stretch
    for (size_t i = 0; i < n; ++i) block[i] = i > 0 && m[i].tick == m[i - 1].tick + 1 ? block[i - 1] : i;
    std::vector<double> sum(n + 1, 0.0);
    for (size_t i = 0; i < n; ++i) sum[i + 1] = sum[i] + m[i].intensity;
    size_t end = n;  // one past i's stretch
    for (size_t i = n; i-- > 0;) {
      if (i + 1 < n && block[i + 1] != block[i]) end = i + 1;
      const size_t lo = std::max(block[i], i >= k ? i - k : 0), hi = std::min(end, i + k + 1);
      level[i] = (sum[hi] - sum[lo]) / static_cast<double>(hi - lo);
    }
  }
  std::vector<Part> trend(n, Part::kStable);
  for (size_t i = 0; i < n; ++i) {
    size_t a = i, b = i + w;
    if (!contiguous(a, b)) {
      if (i < w || !contiguous(i - w, i)) continue;  // too short a stretch to judge: stable
      a = i - w, b = i;
    }
    const double i0 = level[a], i1 = level[b];
    if (i1 > i0 * (1 + p.stable_band)) trend[i] = Part::kRising;
    else if (i1 < i0 * (1 - p.stable_band)) trend[i] = Part::kDropping;
  }
  // Maximal stretches of one action and one trend; short ones are fluctuating
  // and merge with fluctuating neighbours.
  std::vector<PartRun> runs;
  for (size_t i = 0; i < n;) {
    size_t j = i + 1;
    // A run never spans a gap in the ticks (a missed reading, an episode boundary).
    const bool mixed = p.dropping_any_action && trend[i] == Part::kDropping;
    while (j < n && (mixed || m[j].action == m[i].action) && trend[j] == trend[i] && m[j].tick == m[j - 1].tick + 1) ++j;
    PartRun r{i, j, m[i].action, trend[i], m[i].action, false};
    if (j - i < static_cast<size_t>(p.min_run)) r.part = Part::kFluctuating;
    if (!runs.empty() && runs.back().part == Part::kFluctuating && r.part == Part::kFluctuating &&
        m[i].tick == m[i - 1].tick + 1)
      runs.back().end = j;
    else runs.push_back(r);
    i = j;
  }
  // Dropping runs borrow from the next rising run, if only a fluctuating
  // stretch (the explorer's search) of at most borrow_gap pairs lies between.
  for (size_t k = 0; k < runs.size(); ++k) {
    PartRun& r = runs[k];
    if (r.part == Part::kRising || r.part == Part::kStable) {
      r.used = true;
    } else if (r.part == Part::kDropping) {
      for (size_t q = k + 1; q < runs.size() && runs[q].begin <= r.end + static_cast<size_t>(p.borrow_gap); ++q) {
        if (runs[q].part == Part::kRising) {
          r.trained_as = runs[q].action;
          r.used = true;
        }
        if (runs[q].part != Part::kFluctuating) break;
      }
    }
  }
  return runs;
}

std::vector<Part> PartPerPair(std::span<const memory::SensorActionPair> m, const PrincipleParams& p) {
  std::vector<Part> parts(m.size(), Part::kFluctuating);
  for (const PartRun& r : Segment(m, p))
    for (size_t i = r.begin; i < r.end; ++i) parts[i] = r.part;
  return parts;
}

TrainingSet PrincipleSet(std::span<const memory::SensorActionPair> m, const PrincipleParams& p, std::vector<PartRun>* runs_out,
                         PrincipleStats* stats) {
  p.Validate();
  SHOAL_THROW_UNLESS(m.size() >= static_cast<size_t>(std::max(p.history, p.min_run)),
                     "memory has " + std::to_string(m.size()) + " pairs; principle parts needs at least " +
                         std::to_string(std::max(p.history, p.min_run)) + " (history and min_run)");
  const std::vector<PartRun> runs = Segment(m, p);
  TrainingSet set;
  set.history = p.history;
  set.reading_size = 3;
  PrincipleStats st;
  const auto k = static_cast<size_t>(p.history);
  for (const PartRun& r : runs) {
    ++st.runs[static_cast<int>(r.part)];
    if (r.part == Part::kDropping) (r.used ? st.dropping_borrowed : st.dropping_unused) += 1;
    if (!r.used) continue;
    const char* names[3] = {"left", "straight", "right"};
    std::string label = std::string(r.part == Part::kRising ? "RC_" : r.part == Part::kStable ? "SC_" : "DC_") +
                        names[r.action + 1];
    if (r.part == Part::kDropping && p.dropping_any_action) label = "DC_any";
    if (r.part == Part::kDropping) label += std::string("->") + names[r.trained_as + 1];
    for (size_t i = std::max(r.begin, k - 1); i < r.end; i += static_cast<size_t>(p.stride)) {
      if (m[i].tick - m[i + 1 - k].tick != k - 1) continue;  // the window would span a gap
      TrainingExample e;
      e.window.reserve(3 * k);
      for (size_t t = i + 1 - k; t <= i; ++t) {
        e.window.push_back(m[t].left);
        e.window.push_back(m[t].right);
        e.window.push_back(m[t].intensity);
      }
      e.action = r.trained_as;
      e.set = label;
      set.examples.push_back(std::move(e));
    }
  }
  if (p.mirror) st.mirrored = AppendMirrors(set);
  if (runs_out) *runs_out = runs;
  if (stats) *stats = st;
  return set;
}

}  // namespace shoal::learn
