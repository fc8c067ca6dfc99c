// Band plans (§4.1.4, Tables 4.3 and 4.4): each robot of a formation chirps
// in its own band of the usable range, so that a follower hears only its
// leader. The loudspeakers' strong 2nd harmonic would land in another
// robot's band, so a plan may keep every band `guard` away from every other
// band *and* from every other band's harmonics. Bands are placed greedily
// from the bottom of the range, each at the lowest start that keeps clear —
// which is how the dissertation's tables were drawn.
#pragma once

#include <string>
#include <vector>

namespace shoal::acoustics {

struct Band {
  double lo = 0, hi = 0;  // Hz
  double width() const { return hi - lo; }
  bool operator==(const Band&) const = default;
};

struct BandPlanParams {
  double range_lo = 300, range_hi = 4000;  // usable, Hz
  double width = 200, guard = 200;         // Hz
  int harmonics = 2;  // avoid harmonics 2..harmonics of every band (1: none; 3: also the 3rd)
  void Validate() const;
};

// "300-500" -> {300, 500}; throws std::invalid_argument "'TEXT': expected
// LO-HI in Hz, e.g. 300-500" for anything else (callers prefix the flag).
Band ParseBand(const std::string& text);

// The harmonic h of a band: both ends multiplied (Table 4.3).
Band Harmonic(const Band& b, int h);

// As many bands as fit, lowest first.
std::vector<Band> FitBands(const BandPlanParams& p);

// `robots` bands; throws std::invalid_argument saying how many fit when
// they do not.
std::vector<Band> PlanBands(int robots, const BandPlanParams& p);

// Empty if `bands` keeps every rule of `p` (inside the range, `guard` apart,
// clear of each other's harmonics); else what is wrong, naming the bands.
std::string CheckPlan(const std::vector<Band>& bands, const BandPlanParams& p);

}  // namespace shoal::acoustics
