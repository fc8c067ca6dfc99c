#include "common/acoustics/band_plan.h"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace shoal::acoustics {
namespace {

// Closer than `guard` (or overlapping)?
bool TooClose(const Band& a, const Band& b, double guard) {
  constexpr double kSlack = 1e-9;  // bands exactly `guard` apart are fine
  return a.lo < b.hi + guard - kSlack && b.lo < a.hi + guard - kSlack;
}

std::string Name(const Band& b) {
  std::ostringstream s;
  s << b.lo << "-" << b.hi << " Hz";
  return s.str();
}

}  // namespace

void BandPlanParams::Validate() const {
  auto bad = [](const std::string& w) { throw std::invalid_argument(w); };
  if (!(range_lo > 0 && range_hi > range_lo)) bad("band range " + std::to_string(range_lo) + "-" + std::to_string(range_hi) + " Hz: expected 0 < lo < hi");
  if (!(width > 0)) bad("band width = " + std::to_string(width) + ": expected > 0 Hz");
  if (!(guard >= 0)) bad("band guard = " + std::to_string(guard) + ": expected >= 0 Hz");
  if (harmonics < 1 || harmonics > 3) bad("harmonics = " + std::to_string(harmonics) + ": expected 1 (none), 2 or 3");
}

Band ParseBand(const std::string& text) {
  double lo = 0, hi = 0;
  char dash = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%lf%c%lf%c", &lo, &dash, &hi, &extra) != 3 || dash != '-' || !(lo > 0) || !(hi > lo))
    throw std::invalid_argument("'" + text + "': expected LO-HI in Hz, e.g. 300-500");
  return {lo, hi};
}

Band Harmonic(const Band& b, int h) { return {b.lo * h, b.hi * h}; }

std::vector<Band> FitBands(const BandPlanParams& p) {
  p.Validate();
  std::vector<Band> bands;
  double start = p.range_lo;
  while (start + p.width <= p.range_hi + 1e-9) {
    const Band c{start, start + p.width};
    // The lowest start past whatever this candidate runs into; none: placed.
    double next = start;
    for (const Band& b : bands) {
      for (int h = 1; h <= p.harmonics; ++h) {
        const Band bh = Harmonic(b, h);  // h = 1: the band itself
        if (TooClose(c, bh, p.guard)) next = std::max(next, bh.hi + p.guard);
        const Band ch = Harmonic(c, h);  // the candidate's harmonics must miss existing bands
        if (h > 1 && TooClose(ch, b, p.guard)) next = std::max(next, (b.hi + p.guard) / h);
      }
    }
    if (next == start) {
      bands.push_back(c);
      next = c.hi + p.guard;
    }
    start = next;
  }
  return bands;
}

std::vector<Band> PlanBands(int robots, const BandPlanParams& p) {
  if (robots < 1) throw std::invalid_argument("band plan for " + std::to_string(robots) + " robots: expected >= 1");
  std::vector<Band> all = FitBands(p);
  if (static_cast<int>(all.size()) < robots) {
    std::ostringstream s;
    s << robots << " robots do not fit in " << p.range_lo << "-" << p.range_hi << " Hz with " << p.width
      << " Hz bands " << p.guard << " Hz apart" << (p.harmonics > 1 ? " clear of " + std::string(p.harmonics == 2 ? "2nd harmonics" : "2nd and 3rd harmonics") : "")
      << ": " << all.size() << " fit (widen the range, narrow the bands or the guard)";
    throw std::invalid_argument(s.str());
  }
  all.resize(static_cast<size_t>(robots));
  return all;
}

std::string CheckPlan(const std::vector<Band>& bands, const BandPlanParams& p) {
  p.Validate();
  if (bands.empty()) return "the band plan is empty";
  for (size_t i = 0; i < bands.size(); ++i) {
    const Band& a = bands[i];
    if (!(a.hi > a.lo)) return "band " + std::to_string(i) + " (" + Name(a) + ") is empty";
    if (a.lo < p.range_lo - 1e-9 || a.hi > p.range_hi + 1e-9)
      return "band " + std::to_string(i) + " (" + Name(a) + ") is outside the usable range " + Name({p.range_lo, p.range_hi});
    for (size_t j = 0; j < bands.size(); ++j) {
      if (j == i) continue;
      const Band& b = bands[j];
      if (j > i && TooClose(a, b, p.guard))
        return "bands " + std::to_string(i) + " (" + Name(a) + ") and " + std::to_string(j) + " (" + Name(b) +
               ") are closer than the guard of " + std::to_string(p.guard) + " Hz";
      for (int h = 2; h <= p.harmonics; ++h)
        if (TooClose(a, Harmonic(b, h), p.guard))
          return "band " + std::to_string(i) + " (" + Name(a) + ") is on the " + (h == 2 ? "2nd" : "3rd") +
                 " harmonic of band " + std::to_string(j) + " (" + Name(Harmonic(b, h)) + ")";
    }
  }
  return "";
}

}  // namespace shoal::acoustics
